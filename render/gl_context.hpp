#pragma once
/// @file gl_context.hpp
/// A headless OpenGL 4.5 core context. Two backends behind one interface:
///  - osmesa (default): Mesa's off-screen library on llvmpipe. Mesa 25.1
///    removed OSMesa; Debian 12 ships Mesa 22.3 and Debian 13 ships 25.0,
///    the last release that has it.
///  - egl: EGL on EGL_PLATFORM_SURFACELESS_MESA with no surface at all, the
///    way forward once OSMesa is gone.
/// Either way the renderer draws into its own framebuffer object, never into
/// the backend's buffer. Backend headers stay in the .cpp files.

#include <memory>
#include <string>

#include "render/gl_api.hpp"

namespace uavform::render {

enum class Backend { kOsmesa, kEgl };
Backend ParseBackend(const std::string& name);  ///< "osmesa" or "egl"; throws otherwise
const char* ToString(Backend b);

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const GlApi& api() const { return api_; }
  /// "OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string Describe() const;
  Backend backend() const { return backend_; }

 protected:
  GlContext(Backend b) : backend_(b) {}
  void Publish(GlApi api);  ///< stores the table and makes it current
  void Unpublish();

 private:
  Backend backend_;
  GlApi api_;
};

/// Creates a current context. Throws std::runtime_error with the backend's
/// own error if it cannot. Pins llvmpipe's thread count (LP_NUM_THREADS, 2
/// unless set) before the first context so that renders are reproducible.
std::unique_ptr<GlContext> CreateGlContext(Backend backend);

}  // namespace uavform::render
