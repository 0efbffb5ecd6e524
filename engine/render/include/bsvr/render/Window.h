// engine/render: a desktop window with an OpenGL 4.5 core context (GLFW), plus the small amount of
// input a fly camera needs, expressed in project terms (no GLFW key codes leak out).
// Window::create fails with a one-line message when there is no display (DISPLAY / WAYLAND_DISPLAY
// unset, or GLFW cannot initialise), so batch tools can fall back to an OffscreenContext.
#pragma once
#include <glm/vec2.hpp>

#include <memory>
#include <string>

#include "bsvr/core/Result.h"
#include "bsvr/render/Context.h"

namespace bsvr::render {

enum class Key { W, A, S, D, Q, E, Shift, Control, Space, Escape };
enum class MouseButton { Left, Right, Middle };

struct WindowOptions {
  bool vsync = true;
  bool resizable = true;
  bool visible = true;
};

class Window final : public Context {
 public:
  static core::Result<std::unique_ptr<Window>> create(const std::string& title, int width, int height,
                                                      const WindowOptions& options = {});
  ~Window() override;

  int width() const override;   // framebuffer pixels
  int height() const override;
  void swapBuffers() override;
  ProcAddress getProcAddress(const char* name) const override;

  // Processes pending events; updates key/mouse state and mouseDelta().
  void poll();
  bool shouldClose() const;
  void setShouldClose(bool close);
  void setTitle(const std::string& title);
  void setVsync(bool on);

  bool keyDown(Key key) const;
  bool mouseDown(MouseButton button) const;
  glm::dvec2 mousePosition() const;  // window coordinates, top-left origin
  glm::dvec2 mouseDelta() const;     // movement during the last poll()
  // Hides and captures the cursor (mouse-look) or releases it.
  void setCursorCaptured(bool captured);
  glm::ivec2 windowSize() const;  // in screen coordinates (may differ from the framebuffer)

  struct Native;  // GLFW state, private to engine/render

 private:
  Window() = default;
  void makeCurrentImpl() override;

  std::unique_ptr<Native> m_native;
};

}  // namespace bsvr::render
