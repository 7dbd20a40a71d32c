// OSMesa backend. OSMesa needs a client buffer to make a context current; a
// 1 x 1 one is enough because the renderer draws into its own framebuffer.
#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "render/gl_context.hpp"

namespace uavform::render {
namespace {

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : GlContext(Backend::kOsmesa), buffer_(4) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                           OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) {
      throw std::runtime_error("OsmesaContext: OSMesaCreateContextAttribs() could not create an OpenGL 4.5 core context");
    }
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      OSMesaDestroyContext(ctx_);
      throw std::runtime_error("OsmesaContext: OSMesaMakeCurrent() failed");
    }
    try {
      Publish(LoadGlApi([](const char* n) { return reinterpret_cast<void*>(OSMesaGetProcAddress(n)); }, "OSMesa"));
    } catch (...) {
      OSMesaDestroyContext(ctx_);
      throw;
    }
  }
  ~OsmesaContext() override {
    Unpublish();
    OSMesaDestroyContext(ctx_);
  }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsmesaContext() { return std::make_unique<OsmesaContext>(); }

}  // namespace uavform::render
