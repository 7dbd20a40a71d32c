#include "render/shared_library.hpp"

#include <dlfcn.h>

#include <stdexcept>

namespace uavform::render {

SharedLibrary::SharedLibrary(const std::string& name) : name_(name) {
  handle_ = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle_) {
    // glibc's reason starts with the name again ("libX.so: cannot open shared
    // object file: No such file or directory"); keep only the reason.
    std::string why = dlerror();
    if (why.rfind(name + ": ", 0) == 0) why.erase(0, name.size() + 2);
    throw std::runtime_error("cannot load " + name + ": " + why);
  }
}

SharedLibrary::~SharedLibrary() {
  if (handle_) dlclose(handle_);
}

void* SharedLibrary::Find(const char* symbol) const { return dlsym(handle_, symbol); }

void* SharedLibrary::Require(const char* symbol) const {
  void* p = Find(symbol);
  if (!p) throw std::runtime_error(name_ + " has no " + symbol);
  return p;
}

}  // namespace uavform::render
