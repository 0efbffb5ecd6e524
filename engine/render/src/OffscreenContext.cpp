// OSMesa is the only thing this file talks to; it must not include <GL/glcorearb.h> (osmesa.h pulls
// in the legacy <GL/gl.h>, and the two cannot share a translation unit).
#include <GL/osmesa.h>

#include <cstdint>
#include <vector>

#include "bsvr/render/Context.h"

namespace bsvr::render {

struct OffscreenContext::Native {
  OSMesaContext context = nullptr;
  std::vector<std::uint32_t> buffer;  // RGBA8, bottom row first (OSMesa's default)
  void (*finish)() = nullptr;
};

namespace {
constexpr int kMaxSize = 16384;
}

core::Result<std::unique_ptr<OffscreenContext>> OffscreenContext::create(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxSize || height > kMaxSize)
    return core::fail("render::OffscreenContext::create(): size {}x{} is outside 1..{}", width, height,
                      kMaxSize);
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         8,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  auto native = std::make_unique<Native>();
  native->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!native->context)
    return core::fail("render::OffscreenContext::create(): OSMesa could not create an OpenGL 4.5 core "
                      "context (needs Mesa with llvmpipe)");
  std::unique_ptr<OffscreenContext> ctx(new OffscreenContext());
  ctx->m_native = std::move(native);
  if (auto st = ctx->resize(width, height); !st) return st.error();
  ctx->m_native->finish = reinterpret_cast<void (*)()>(OSMesaGetProcAddress("glFinish"));
  if (!ctx->m_native->finish)
    return core::fail("render::OffscreenContext::create(): OSMesa does not provide glFinish");
  return ctx;
}

OffscreenContext::~OffscreenContext() {
  if (!m_native || !m_native->context) return;
  if (OSMesaGetCurrentContext() == m_native->context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(m_native->context);
}

core::Status OffscreenContext::resize(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxSize || height > kMaxSize)
    return core::fail("render::OffscreenContext::resize(): size {}x{} is outside 1..{}", width, height,
                      kMaxSize);
  m_native->buffer.assign(static_cast<std::size_t>(width) * height, 0u);
  if (!OSMesaMakeCurrent(m_native->context, m_native->buffer.data(), GL_UNSIGNED_BYTE, width, height))
    return core::fail("render::OffscreenContext::resize(): OSMesaMakeCurrent failed for {}x{}", width,
                      height);
  m_width = width;
  m_height = height;
  markCurrent();
  return {};
}

void OffscreenContext::makeCurrentImpl() {
  OSMesaMakeCurrent(m_native->context, m_native->buffer.data(), GL_UNSIGNED_BYTE, m_width, m_height);
}

void OffscreenContext::swapBuffers() {
  makeCurrent();
  m_native->finish();
}

Context::ProcAddress OffscreenContext::getProcAddress(const char* name) const {
  return reinterpret_cast<ProcAddress>(OSMesaGetProcAddress(name));
}

}  // namespace bsvr::render
