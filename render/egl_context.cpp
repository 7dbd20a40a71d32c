// EGL backend: Mesa's surfaceless platform, an OpenGL (not ES) 4.5 core
// context made current with no surface (EGL_KHR_surfaceless_context).
// libEGL (glvnd's dispatcher, which loads Mesa's libEGL_mesa) is loaded at
// run time (shared_library.hpp) and every GL function comes from
// eglGetProcAddress.
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>

#include "render/gl_context.hpp"
#include "render/shared_library.hpp"

namespace uavform::render {
namespace {

constexpr const char* kPackages = "Debian packages libegl1 and libegl-mesa0";

// The entry points uavform calls, resolved from the loaded library. The
// prototypes in EGL/egl.h give the types; nothing links against them.
struct EglApi {
#define UAVFORM_EGL_FUNCTIONS(X) \
  X(GetProcAddress)              \
  X(GetError)                    \
  X(Initialize)                  \
  X(Terminate)                   \
  X(BindAPI)                     \
  X(ChooseConfig)                \
  X(CreateContext)               \
  X(DestroyContext)              \
  X(MakeCurrent)
  explicit EglApi(SharedLibrary library) : lib(std::move(library)) {
#define UAVFORM_EGL_LOAD(name) name = lib.Function<decltype(&::egl##name)>("egl" #name);
    UAVFORM_EGL_FUNCTIONS(UAVFORM_EGL_LOAD)
#undef UAVFORM_EGL_LOAD
  }
  SharedLibrary lib;
#define UAVFORM_EGL_MEMBER(name) decltype(&::egl##name) name = nullptr;
  UAVFORM_EGL_FUNCTIONS(UAVFORM_EGL_MEMBER)
#undef UAVFORM_EGL_MEMBER
#undef UAVFORM_EGL_FUNCTIONS
};

class EglContext final : public GlContext {
 public:
  explicit EglContext(const std::string& library) : GlContext(Backend::kEgl), egl_(Load(library)) {
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(egl_.GetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) throw std::runtime_error(std::string("EGL backend: eglGetPlatformDisplayEXT is not available (") + kPackages + ")");
    dpy_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    // Without Mesa's EGL driver (libegl-mesa0) glvnd finds no vendor for
    // the surfaceless platform and fails here.
    if (dpy_ == EGL_NO_DISPLAY) throw std::runtime_error(Error("eglGetPlatformDisplayEXT(SURFACELESS_MESA)", true));
    InitializeDisplay();
    try {
      if (!egl_.BindAPI(EGL_OPENGL_API)) throw std::runtime_error(Error("eglBindAPI(EGL_OPENGL_API)"));
      const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      EGLConfig config = nullptr;
      EGLint n = 0;
      if (!egl_.ChooseConfig(dpy_, config_attribs, &config, 1, &n) || n < 1) {
        throw std::runtime_error(Error("eglChooseConfig"));
      }
      const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
      ctx_ = egl_.CreateContext(dpy_, config, EGL_NO_CONTEXT, ctx_attribs);
      if (ctx_ == EGL_NO_CONTEXT) throw std::runtime_error(Error("eglCreateContext(OpenGL 4.5 core)"));
      if (!egl_.MakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_)) {
        throw std::runtime_error(Error("eglMakeCurrent(no surface)"));
      }
      Publish(LoadGlApi([this](const char* name) { return reinterpret_cast<void*>(egl_.GetProcAddress(name)); }, "EGL"));
    } catch (...) {
      Release();
      throw;
    }
  }
  ~EglContext() override {
    Unpublish();
    Release();
  }

 private:
  static EglApi Load(const std::string& library) {
    try {
      return EglApi(SharedLibrary(library));
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string("EGL backend: ") + e.what() + " (" + kPackages + ")");
    }
  }
  std::string Error(const char* call, bool name_packages = false) const {
    char buf[200];
    std::snprintf(buf, sizeof buf, "EGL backend: %s failed (EGL error 0x%04x)%s", call, egl_.GetError(),
                  name_packages ? "; Mesa's EGL driver is in the Debian package libegl-mesa0" : "");
    return buf;
  }
  // The surfaceless display is one per process, shared by the contexts of
  // all threads, and eglTerminate would end it for all of them; so it is
  // initialised with the first context and terminated with the last.
  struct DisplayUsers {
    std::mutex mu;
    int count = 0;
  };
  static DisplayUsers& Users() {
    static DisplayUsers users;
    return users;
  }
  void InitializeDisplay() {
    std::lock_guard<std::mutex> lock(Users().mu);
    EGLint major = 0, minor = 0;
    if (Users().count == 0 && !egl_.Initialize(dpy_, &major, &minor)) throw std::runtime_error(Error("eglInitialize", true));
    ++Users().count;
  }
  void Release() {
    egl_.MakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (ctx_ != EGL_NO_CONTEXT) egl_.DestroyContext(dpy_, ctx_);
    std::lock_guard<std::mutex> lock(Users().mu);
    if (--Users().count == 0) egl_.Terminate(dpy_);
  }
  EglApi egl_;
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext(const std::string& library) {
  return std::make_unique<EglContext>(library);
}

}  // namespace uavform::render
