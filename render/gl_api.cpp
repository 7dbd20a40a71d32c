#include "render/gl_api.hpp"

#include <stdexcept>
#include <string>

namespace uavform::render {
namespace {
// Each thread has its own current context (OSMesa and EGL make a context
// current per thread), so the table is per thread too.
thread_local const GlApi* g_current = nullptr;
}

GlApi LoadGlApi(const GlProcLoader& loader, const char* backend) {
  GlApi api;
#define UAVFORM_GL_LOAD(type, name)                                                                   \
  api.name = reinterpret_cast<type>(loader("gl" #name));                                              \
  if (!api.name) {                                                                                    \
    throw std::runtime_error(std::string("LoadGlApi(): ") + backend + " has no gl" #name);           \
  }
  UAVFORM_GL_FUNCTIONS(UAVFORM_GL_LOAD)
#undef UAVFORM_GL_LOAD
  return api;
}

const GlApi& Gl() {
  if (!g_current) throw std::logic_error("render::Gl(): no GL context is current");
  return *g_current;
}

void SetCurrentGlApi(const GlApi* api) { g_current = api; }

}  // namespace uavform::render
