#pragma once
/// @file shared_library.hpp
/// A shared library loaded at run time (dlopen), so that only the commands
/// that need it pay for mapping and relocating it. The OpenGL backends load
/// libOSMesa / libEGL this way: Mesa's drivers pull in libLLVM, which alone
/// costs a process tens of milliseconds in the dynamic loader.

#include <string>

namespace uavform::render {

/// Owns one dlopen handle. The library is opened with RTLD_LOCAL (its symbols
/// do not leak into the process: OSMesa and libEGL both export gl*) and
/// RTLD_NODELETE: Mesa and LLVM are not safe to unmap while the process runs
/// (they register exit handlers and keep thread-local state), so closing the
/// handle only drops the reference.
class SharedLibrary {
 public:
  /// name: a file name searched the way the dynamic loader does (e.g.
  /// "libOSMesa.so.8") or a path. Throws std::runtime_error
  /// "cannot load NAME: <the loader's reason>".
  explicit SharedLibrary(const std::string& name);
  ~SharedLibrary();
  SharedLibrary(SharedLibrary&& o) noexcept : handle_(o.handle_), name_(std::move(o.name_)) { o.handle_ = nullptr; }
  SharedLibrary& operator=(SharedLibrary&&) = delete;
  SharedLibrary(const SharedLibrary&) = delete;
  SharedLibrary& operator=(const SharedLibrary&) = delete;

  /// The address of symbol, or nullptr if the library has none.
  void* Find(const char* symbol) const;
  /// The function symbol as type F; throws std::runtime_error
  /// "NAME has no SYMBOL" if it is missing.
  template <class F>
  F Function(const char* symbol) const {
    return reinterpret_cast<F>(Require(symbol));
  }
  const std::string& name() const { return name_; }

 private:
  void* Require(const char* symbol) const;
  void* handle_ = nullptr;
  std::string name_;
};

}  // namespace uavform::render
