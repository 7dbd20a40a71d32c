// EGL backend: Mesa's surfaceless platform, an OpenGL (not ES) 4.5 core
// context made current with no surface (EGL_KHR_surfaceless_context).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "render/gl_context.hpp"

namespace uavform::render {
namespace {

std::string EglError(const char* call) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "EglContext: %s failed (EGL error 0x%04x)", call, eglGetError());
  return buf;
}

class EglContext final : public GlContext {
 public:
  EglContext() : GlContext(Backend::kEgl) {
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) throw std::runtime_error("EglContext: eglGetPlatformDisplayEXT is not available");
    dpy_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy_ == EGL_NO_DISPLAY) throw std::runtime_error(EglError("eglGetPlatformDisplayEXT(SURFACELESS_MESA)"));
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy_, &major, &minor)) throw std::runtime_error(EglError("eglInitialize"));
    try {
      if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error(EglError("eglBindAPI(EGL_OPENGL_API)"));
      const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
      EGLConfig config = nullptr;
      EGLint n = 0;
      if (!eglChooseConfig(dpy_, config_attribs, &config, 1, &n) || n < 1) {
        throw std::runtime_error(EglError("eglChooseConfig"));
      }
      const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
      ctx_ = eglCreateContext(dpy_, config, EGL_NO_CONTEXT, ctx_attribs);
      if (ctx_ == EGL_NO_CONTEXT) throw std::runtime_error(EglError("eglCreateContext(OpenGL 4.5 core)"));
      if (!eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_)) {
        throw std::runtime_error(EglError("eglMakeCurrent(no surface)"));
      }
      Publish(LoadGlApi([](const char* name) { return reinterpret_cast<void*>(eglGetProcAddress(name)); }, "EGL"));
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
  void Release() {
    eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (ctx_ != EGL_NO_CONTEXT) eglDestroyContext(dpy_, ctx_);
    eglTerminate(dpy_);
  }
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext() { return std::make_unique<EglContext>(); }

}  // namespace uavform::render
