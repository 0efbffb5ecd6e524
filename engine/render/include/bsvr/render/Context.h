// engine/render: a place to draw — an OpenGL 4.5 core context plus its default framebuffer.
// Two kinds exist: OffscreenContext (OSMesa, no display: tests, batch screenshots) and Window (GLFW).
// The Renderer draws through whichever one it was created with and loads its GL entry points from
// the context's own getProcAddress, because offscreen and windowed GL live in different libraries.
// Contexts are not thread-safe; use one from the thread that created it. A context must outlive every
// Renderer created on it.
#pragma once
#include <memory>

#include "bsvr/core/Result.h"

namespace bsvr::render {

class Context {
 public:
  using ProcAddress = void (*)();

  virtual ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Makes this context current on the calling thread (cheap when it already is).
  void makeCurrent();
  // Framebuffer size in pixels (for a window this can differ from the window size on HiDPI).
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Presents the frame (window) or waits until it is finished (offscreen).
  virtual void swapBuffers() = 0;
  // Address of a GL function for this context ("glDrawArrays"), nullptr when unknown. The renderer
  // uses this to fill its function table; applications do not need it.
  virtual ProcAddress getProcAddress(const char* name) const = 0;

 protected:
  Context() = default;
  virtual void makeCurrentImpl() = 0;
  // Called by subclasses whose native context was made current behind makeCurrent()'s back.
  void markCurrent();
  // Called when the thread's native current context may have changed unseen (a window destroyed),
  // so that the next makeCurrent() of any context rebinds for real.
  static void forgetCurrent();
};

// An OSMesa (software, llvmpipe) GL 4.5 core context rendering into memory: no display needed.
class OffscreenContext final : public Context {
 public:
  static core::Result<std::unique_ptr<OffscreenContext>> create(int width, int height);
  ~OffscreenContext() override;

  int width() const override { return m_width; }
  int height() const override { return m_height; }
  void swapBuffers() override;  // glFinish
  ProcAddress getProcAddress(const char* name) const override;
  // Reallocates the colour buffer; the context becomes current. Fails for sizes < 1 or too large.
  core::Status resize(int width, int height);

  struct Native;  // OSMesa state, private to engine/render

 private:
  OffscreenContext() = default;
  void makeCurrentImpl() override;

  std::unique_ptr<Native> m_native;
  int m_width = 0;
  int m_height = 0;
};

}  // namespace bsvr::render
