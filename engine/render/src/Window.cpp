#define GLFW_INCLUDE_NONE
#include "bsvr/render/Window.h"

#include <GLFW/glfw3.h>

#include <cstdlib>
#include <string>

namespace bsvr::render {

struct Window::Native {
  GLFWwindow* window = nullptr;
  glm::dvec2 lastMouse{0.0};
  glm::dvec2 delta{0.0};
  bool haveMouse = false;
};

namespace {
// GLFW is process-global: initialise with the first window, terminate with the last.
int g_windows = 0;
std::string g_lastError;

void onGlfwError(int code, const char* description) {
  g_lastError = std::string(description ? description : "unknown error") + " (GLFW error " +
                std::to_string(code) + ")";
}

bool envSet(const char* name) {
  const char* v = std::getenv(name);
  return v && *v;
}

int glfwKey(Key key) {
  switch (key) {
    case Key::W: return GLFW_KEY_W;
    case Key::A: return GLFW_KEY_A;
    case Key::S: return GLFW_KEY_S;
    case Key::D: return GLFW_KEY_D;
    case Key::Q: return GLFW_KEY_Q;
    case Key::E: return GLFW_KEY_E;
    case Key::Shift: return GLFW_KEY_LEFT_SHIFT;
    case Key::Control: return GLFW_KEY_LEFT_CONTROL;
    case Key::Space: return GLFW_KEY_SPACE;
    case Key::Escape: return GLFW_KEY_ESCAPE;
  }
  return GLFW_KEY_UNKNOWN;
}
}  // namespace

core::Result<std::unique_ptr<Window>> Window::create(const std::string& title, int width, int height,
                                                     const WindowOptions& options) {
  if (width < 1 || height < 1)
    return core::fail("render::Window::create(): '{}': size {}x{} must be positive", title, width, height);
  if (!envSet("DISPLAY") && !envSet("WAYLAND_DISPLAY"))
    return core::fail("render::Window::create(): '{}': no display (DISPLAY and WAYLAND_DISPLAY are "
                      "unset); use an OffscreenContext for headless rendering", title);
  glfwSetErrorCallback(onGlfwError);
  if (g_windows == 0) {
    g_lastError.clear();
    if (!glfwInit())
      return core::fail("render::Window::create(): '{}': GLFW could not initialise: {}", title,
                        g_lastError);
  }
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, options.resizable ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  g_lastError.clear();
  GLFWwindow* handle = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
  if (!handle) {
    if (g_windows == 0) glfwTerminate();
    return core::fail("render::Window::create(): '{}': no OpenGL 4.5 core window: {}", title,
                      g_lastError);
  }
  ++g_windows;
  std::unique_ptr<Window> w(new Window());
  w->m_native = std::make_unique<Native>();
  w->m_native->window = handle;
  glfwMakeContextCurrent(handle);
  w->markCurrent();
  glfwSwapInterval(options.vsync ? 1 : 0);
  return w;
}

Window::~Window() {
  if (!m_native || !m_native->window) return;
  if (glfwGetCurrentContext() == m_native->window) glfwMakeContextCurrent(nullptr);
  glfwDestroyWindow(m_native->window);
  if (--g_windows == 0) glfwTerminate();
  // Unbinding a GLX context also clears Mesa's shared current context, which an OSMesa context on
  // this thread relied on.
  forgetCurrent();
}

void Window::makeCurrentImpl() {
  // OSMesa and Mesa's GLX share one "current context" slot (libglapi). When an offscreen context
  // took it, GLX still believes this window is current and would skip the rebind, so unbind first.
  if (glfwGetCurrentContext() == m_native->window) glfwMakeContextCurrent(nullptr);
  glfwMakeContextCurrent(m_native->window);
}

int Window::width() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(m_native->window, &w, &h);
  return w;
}

int Window::height() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(m_native->window, &w, &h);
  return h;
}

glm::ivec2 Window::windowSize() const {
  int w = 0, h = 0;
  glfwGetWindowSize(m_native->window, &w, &h);
  return {w, h};
}

void Window::swapBuffers() {
  makeCurrent();
  glfwSwapBuffers(m_native->window);
}

Context::ProcAddress Window::getProcAddress(const char* name) const {
  // glfwGetProcAddress answers for the current context.
  const_cast<Window*>(this)->makeCurrent();
  return reinterpret_cast<ProcAddress>(glfwGetProcAddress(name));
}

void Window::poll() {
  glfwPollEvents();
  glm::dvec2 pos = mousePosition();
  m_native->delta = m_native->haveMouse ? pos - m_native->lastMouse : glm::dvec2(0.0);
  m_native->lastMouse = pos;
  m_native->haveMouse = true;
}

bool Window::shouldClose() const { return glfwWindowShouldClose(m_native->window) != 0; }
void Window::setShouldClose(bool close) { glfwSetWindowShouldClose(m_native->window, close ? 1 : 0); }
void Window::setTitle(const std::string& title) { glfwSetWindowTitle(m_native->window, title.c_str()); }

void Window::setVsync(bool on) {
  makeCurrent();
  glfwSwapInterval(on ? 1 : 0);
}

bool Window::keyDown(Key key) const {
  GLFWwindow* w = m_native->window;
  if (key == Key::Shift)
    return glfwGetKey(w, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
  if (key == Key::Control)
    return glfwGetKey(w, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
           glfwGetKey(w, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
  return glfwGetKey(w, glfwKey(key)) == GLFW_PRESS;
}

bool Window::mouseDown(MouseButton button) const {
  int b = button == MouseButton::Left ? GLFW_MOUSE_BUTTON_LEFT
          : button == MouseButton::Right ? GLFW_MOUSE_BUTTON_RIGHT
                                         : GLFW_MOUSE_BUTTON_MIDDLE;
  return glfwGetMouseButton(m_native->window, b) == GLFW_PRESS;
}

glm::dvec2 Window::mousePosition() const {
  double x = 0.0, y = 0.0;
  glfwGetCursorPos(m_native->window, &x, &y);
  return {x, y};
}

glm::dvec2 Window::mouseDelta() const { return m_native->delta; }

void Window::setCursorCaptured(bool captured) {
  glfwSetInputMode(m_native->window, GLFW_CURSOR, captured ? GLFW_CURSOR_DISABLED : GLFW_CURSOR_NORMAL);
  m_native->haveMouse = false;  // the jump when capture changes is not a mouse movement
}

}  // namespace bsvr::render
