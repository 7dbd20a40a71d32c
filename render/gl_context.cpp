#include "render/gl_context.hpp"

#include <cstdlib>
#include <stdexcept>

namespace uavform::render {

// Defined in osmesa_context.cpp and egl_context.cpp.
std::unique_ptr<GlContext> CreateOsmesaContext();
std::unique_ptr<GlContext> CreateEglContext();

Backend ParseBackend(const std::string& name) {
  if (name == "osmesa") return Backend::kOsmesa;
  if (name == "egl") return Backend::kEgl;
  throw std::invalid_argument("unknown backend \"" + name + "\" (use osmesa or egl)");
}

const char* ToString(Backend b) { return b == Backend::kOsmesa ? "osmesa" : "egl"; }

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
  setenv("LP_NUM_THREADS", "2", 0);
  return backend == Backend::kOsmesa ? CreateOsmesaContext() : CreateEglContext();
}

}  // namespace uavform::render
