#pragma once
/// @file gl_context.hpp
/// A headless OpenGL 4.5 core context. Two backends behind one interface,
/// each loaded at run time (dlopen) so that commands which draw nothing never
/// map Mesa and LLVM:
///  - osmesa: Mesa's off-screen library on llvmpipe (libOSMesa.so.8, Debian
///    package libosmesa6). Mesa 25.1 removed OSMesa; Debian 12 ships Mesa
///    22.3 and Debian 13 ships 25.0, the last release that has it.
///  - egl: EGL on EGL_PLATFORM_SURFACELESS_MESA with no surface at all
///    (libEGL.so.1 and Mesa's driver: Debian packages libegl1 and
///    libegl-mesa0), the way forward once OSMesa is gone.
///  - auto (the default): osmesa if it starts, else egl.
/// GL functions come from the backend's own GetProcAddress (gl_api.hpp).
/// Either way the renderer draws into its own framebuffer object, never into
/// the backend's buffer. Backend headers stay in the .cpp files.

#include <memory>
#include <string>

#include "render/gl_api.hpp"

namespace uavform::render {

enum class Backend { kAuto, kOsmesa, kEgl };
Backend ParseBackend(const std::string& name);  ///< "auto", "osmesa" or "egl"; throws BadInput otherwise
const char* ToString(Backend b);

/// The library a backend loads: the environment variable
/// UAVFORM_OSMESA_LIBRARY or UAVFORM_EGL_LIBRARY if it is set and not empty
/// (a file name searched as the dynamic loader does, or a path), else
/// libOSMesa.so.8 or libEGL.so.1. Setting one to a name that does not exist
/// hides that backend, e.g. to try the fallback. Not for kAuto.
std::string BackendLibrary(Backend b);

class GlContext {
 public:
  virtual ~GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const GlApi& api() const { return api_; }
  /// "OpenGL 4.5 (Core Profile) Mesa 22.3.6; llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string Describe() const;
  /// The backend in use: kOsmesa or kEgl, never kAuto.
  Backend backend() const { return backend_; }

 protected:
  GlContext(Backend b) : backend_(b) {}
  void Publish(GlApi api);  ///< stores the table and makes it current
  void Unpublish();

 private:
  Backend backend_;
  GlApi api_;
};

/// Creates a current context. Throws std::runtime_error with one line naming
/// the backend, what failed and why (for a missing library: its name and the
/// Debian package that has it); for kAuto, when neither backend starts, both
/// reasons. Pins llvmpipe's thread count (LP_NUM_THREADS, 2 unless set)
/// before the first context so that renders are reproducible.
std::unique_ptr<GlContext> CreateGlContext(Backend backend);

}  // namespace uavform::render
