// OSMesa backend. libOSMesa is loaded at run time (shared_library.hpp) and
// every GL function comes from OSMesaGetProcAddress. OSMesa needs a client
// buffer to make a context current; a tiny one is enough because the
// renderer draws into its own framebuffer.
//
// Quirk: OSMesaMakeCurrent looks up its drawable by format and size
// (osmesa_find_buffer in Mesa's st/osmesa), so contexts whose buffers have
// the same format and size share one drawable. That drawable is not safe to
// use from two threads at once (two drawing threads crashed in Mesa while
// one destroyed its framebuffer objects), so each live context gets a
// buffer width no other live context has.
#include <GL/osmesa.h>

#include <mutex>
#include <set>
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

// Buffer widths of the live contexts: the smallest free one is taken.
class BufferWidths {
 public:
  static int Take() {
    std::lock_guard<std::mutex> lock(mu());
    int w = 1;
    while (used().count(w)) ++w;
    used().insert(w);
    return w;
  }
  static void Give(int w) {
    std::lock_guard<std::mutex> lock(mu());
    used().erase(w);
  }

 private:
  static std::mutex& mu() {
    static std::mutex m;
    return m;
  }
  static std::set<int>& used() {
    static std::set<int> u;
    return u;
  }
};

class OsmesaContext final : public GlContext {
 public:
  explicit OsmesaContext(const std::string& library)
      : GlContext(Backend::kOsmesa), api_(Load(library)), width_(BufferWidths::Take()), buffer_(4 * width_) {
    try {
      Create();
    } catch (...) {
      BufferWidths::Give(width_);
      throw;
    }
  }
  ~OsmesaContext() override {
    Unpublish();
    api_.DestroyContext(ctx_);
    BufferWidths::Give(width_);
  }

 private:
  void Create() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                           OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    ctx_ = api_.CreateContextAttribs(attribs, nullptr);
    if (!ctx_) {
      throw std::runtime_error("OSMesa backend: OSMesaCreateContextAttribs() could not create an OpenGL 4.5 core context");
    }
    if (!api_.MakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, width_, 1)) {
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
  static OsmesaApi Load(const std::string& library) {
    try {
      return OsmesaApi(SharedLibrary(library));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("OSMesa backend: ") + e.what() + " (Debian package libosmesa6)");
    }
  }
  OsmesaApi api_;
  int width_;
  std::vector<unsigned char> buffer_;
  OSMesaContext ctx_ = nullptr;
};

}  // namespace

std::unique_ptr<GlContext> CreateOsmesaContext(const std::string& library) {
  return std::make_unique<OsmesaContext>(library);
}

}  // namespace uavform::render
