#include "GlFunctions.h"

namespace bsvr::render {

core::Status GlFunctions::load(const Context& context) {
#define BSVR_GL_LOAD(type, name)                                                              \
  name = reinterpret_cast<type>(context.getProcAddress("gl" #name));                         \
  if (!name) return core::fail("render::GlFunctions::load(): the GL context has no gl" #name);
  BSVR_GL_FUNCTIONS(BSVR_GL_LOAD)
#undef BSVR_GL_LOAD
  return {};
}

}  // namespace bsvr::render
