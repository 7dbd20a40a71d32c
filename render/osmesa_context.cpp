// OSMesa backend. libOSMesa is loaded at run time (shared_library.hpp) and
// every GL function comes from OSMesaGetProcAddress. OSMesa needs a client
// buffer to make a context current; a 1 x 1 one is enough because the
// renderer draws into its own framebuffer.
#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "render/gl_context.hpp"
#include "render/shared_library.hpp"

namespace uavform::render {
namespace {

// The entry points uavform calls, resolved from the loaded library. The
// prototypes in GL/osmesa.h give the types; nothing links against them.
struct OsmesaApi {
  explicit OsmesaApi(SharedLibrary library)
      : lib(std::move(library)),
        CreateContextAttribs(lib.Function<decltype(&OSMesaCreateContextAttribs)>("OSMesaCreateContextAttribs")),
        MakeCurrent(lib.Function<decltype(&OSMesaMakeCurrent)>("OSMesaMakeCurrent")),
        DestroyContext(lib.Function<decltype(&OSMesaDestroyContext)>("OSMesaDestroyContext")),
        GetProcAddress(lib.Function<decltype(&OSMesaGetProcAddress)>("OSMesaGetProcAddress")) {}
  SharedLibrary lib;
  decltype(&OSMesaCreateContextAttribs) CreateContextAttribs;
  decltype(&OSMesaMakeCurrent) MakeCurrent;
  decltype(&OSMesaDestroyContext) DestroyContext;
  decltype(&OSMesaGetProcAddress) GetProcAddress;
};

class OsmesaContext final : public GlContext {
 public:
  explicit OsmesaContext(const std::string& library)
      : GlContext(Backend::kOsmesa), api_(Load(library)), buffer_(4) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                           OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx_ = api_.CreateContextAttribs(attribs, nullptr);
    if (!ctx_) {
      throw std::runtime_error("OSMesa backend: OSMesaCreateContextAttribs() could not create an OpenGL 4.5 core context");
    }
    if (!api_.MakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      api_.DestroyContext(ctx_);
      throw std::runtime_error("OSMesa backend: OSMesaMakeCurrent() failed");
    }
    try {
      Publish(LoadGlApi([this](const char* n) { return reinterpret_cast<void*>(api_.GetProcAddress(n)); }, "OSMesa"));
    } catch (...) {
      api_.DestroyContext(ctx_);
      throw;
    }
  }
  ~OsmesaContext() override {
    Unpublish();
    api_.DestroyContext(ctx_);
  }

 private:
  static OsmesaApi Load(const std::string& library) {
    try {
      return OsmesaApi(SharedLibrary(library));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("OSMesa backend: ") + e.what() + " (Debian package libosmesa6)");
    }
  }
  OsmesaApi api_;
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsmesaContext(const std::string& library) {
  return std::make_unique<OsmesaContext>(library);
}

}  // namespace uavform::render
