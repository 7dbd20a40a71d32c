#include "render/gl_context.hpp"
#include "io/bad_input.hpp"

#include <cstdlib>
#include <mutex>
#include <stdexcept>

namespace uavform::render {

// Defined in osmesa_context.cpp and egl_context.cpp.
std::unique_ptr<GlContext> CreateOsmesaContext(const std::string& library);
std::unique_ptr<GlContext> CreateEglContext(const std::string& library);

Backend ParseBackend(const std::string& name) {
  if (name == "auto") return Backend::kAuto;
  if (name == "osmesa") return Backend::kOsmesa;
  if (name == "egl") return Backend::kEgl;
  throw BadInput("unknown backend \"" + name + "\" (use auto, osmesa or egl)");
}

const char* ToString(Backend b) {
  switch (b) {
    case Backend::kOsmesa: return "osmesa";
    case Backend::kEgl: return "egl";
    case Backend::kAuto: break;
  }
  return "auto";
}

std::string BackendLibrary(Backend b) {
  if (b == Backend::kAuto) throw std::logic_error("BackendLibrary(): auto is not one library");
  const char* env = std::getenv(b == Backend::kOsmesa ? "UAVFORM_OSMESA_LIBRARY" : "UAVFORM_EGL_LIBRARY");
  if (env && *env) return env;
  return b == Backend::kOsmesa ? "libOSMesa.so.8" : "libEGL.so.1";
}

void GlContext::Publish(GlApi api) {
  api_ = api;
  SetCurrentGlApi(&api_);
}

void GlContext::Unpublish() { SetCurrentGlApi(nullptr); }

std::string GlContext::Describe() const {
  auto str = [&](GLenum e) {
    const GLubyte* s = api_.GetString(e);
    return std::string(s ? reinterpret_cast<const char*>(s) : "?");
  };
  return "OpenGL " + str(GL_VERSION) + "; " + str(GL_RENDERER);
}

std::unique_ptr<GlContext> CreateGlContext(Backend backend) {
  // llvmpipe rasterises in tiles on LP_NUM_THREADS threads; pin the count so
  // that the same input gives the same pixels (setenv does not override).
  static std::once_flag pinned;
  std::call_once(pinned, [] { setenv("LP_NUM_THREADS", "2", 0); });
  switch (backend) {
    case Backend::kOsmesa: return CreateOsmesaContext(BackendLibrary(Backend::kOsmesa));
    case Backend::kEgl: return CreateEglContext(BackendLibrary(Backend::kEgl));
    case Backend::kAuto: break;
  }
  // OSMesa first, the preferred backend; EGL when OSMesa is absent (Mesa
  // 25.1 and later) or cannot start.
  std::string osmesa_error;
  try {
    return CreateOsmesaContext(BackendLibrary(Backend::kOsmesa));
  } catch (const std::runtime_error& e) {
    osmesa_error = e.what();
  }
  try {
    return CreateEglContext(BackendLibrary(Backend::kEgl));
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("no OpenGL backend starts: " + osmesa_error + "; " + e.what());
  }
}

}  // namespace uavform::render
