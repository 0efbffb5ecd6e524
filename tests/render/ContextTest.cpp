// Context lifetime: windows without a display fail cleanly, offscreen contexts and renderers can be
// created and destroyed repeatedly, and two contexts in one process each draw their own frames.
#include <gtest/gtest.h>

#include <bsvr/render/Renderer.h>
#include <bsvr/render/Window.h>

#include <cstdlib>
#include <optional>
#include <string>

#include "RenderTestUtil.h"

using namespace bsvr;
using namespace bsvr::render;
using namespace bsvr::render::testutil;

namespace {
// Unsets an environment variable for the scope of the test and restores it afterwards.
struct ScopedUnsetEnv {
  std::string name;
  std::optional<std::string> old;
  explicit ScopedUnsetEnv(std::string n) : name(std::move(n)) {
    if (const char* v = std::getenv(name.c_str())) old = v;
    unsetenv(name.c_str());
  }
  ~ScopedUnsetEnv() {
    if (old) setenv(name.c_str(), old->c_str(), 1);
  }
};

Camera frontCamera() {
  Camera cam;
  cam.eye = {0, -5, 0};
  cam.target = {0, 0, 0};
  return cam;
}
}  // namespace

TEST(Window, WithoutADisplayCreateFailsWithAClearMessage) {
  ScopedUnsetEnv display("DISPLAY");
  ScopedUnsetEnv wayland("WAYLAND_DISPLAY");
  auto w = Window::create("bsvr test", 320, 240);
  ASSERT_FALSE(w);
  EXPECT_NE(w.message().find("render::Window::create()"), std::string::npos) << w.message();
  EXPECT_NE(w.message().find("no display"), std::string::npos) << w.message();
  EXPECT_EQ(w.message().find('\n'), std::string::npos) << "one line";
}

// Runs only with a display (e.g. under xvfb-run): the same renderer code draws through GLFW's libGL.
TEST(Window, RendersThroughGlfwWhenADisplayExists) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "no DISPLAY (run under xvfb-run to exercise GLFW windows)";
  WindowOptions options;
  options.visible = false;
  options.vsync = false;
  auto w = Window::create("bsvr test", 120, 90, options);
  ASSERT_TRUE(w) << w.message();
  EXPECT_EQ((*w)->width(), 120);
  EXPECT_EQ((*w)->height(), 90);
  auto r = Renderer::create(**w);
  ASSERT_TRUE(r) << r.message();
  // An offscreen context alive at the same time must not disturb the window's GL (and vice versa).
  auto off = OffscreenContext::create(40, 30);
  ASSERT_TRUE(off);
  auto rOff = Renderer::create(**off);
  ASSERT_TRUE(rOff) << rOff.message();
  auto h = (*r)->upload(quad({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {0, 1, 0, 1}));
  auto hOff = (*rOff)->upload(quad({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {1, 0, 0, 1}));
  ASSERT_TRUE(h && hOff);
  for (int frame = 0; frame < 2; ++frame) {
    (*w)->poll();
    (*r)->beginFrame(frontCamera());
    (*r)->draw(*h);
    (*r)->endFrame();
    const auto img = (*r)->readPixels();
    (*w)->swapBuffers();
    (*rOff)->beginFrame(frontCamera());
    (*rOff)->draw(*hOff);
    (*rOff)->endFrame();
    const auto imgOff = (*rOff)->readPixels();
    EXPECT_TRUE(isGreen(px(img, 60, 45))) << "frame " << frame;
    EXPECT_TRUE(isBlack(px(img, 2, 45)));
    EXPECT_TRUE(isRed(px(imgOff, 20, 15))) << "frame " << frame;
  }
  EXPECT_FALSE((*w)->shouldClose());
  EXPECT_FALSE((*w)->keyDown(Key::W));
  EXPECT_EQ((*w)->mouseDelta(), glm::dvec2(0.0));
}

TEST(Window, InvalidSizeIsAnError) { EXPECT_FALSE(Window::create("bsvr test", 0, 240)); }

TEST(OffscreenContext, InvalidSizeIsAnError) {
  EXPECT_FALSE(OffscreenContext::create(0, 10));
  EXPECT_FALSE(OffscreenContext::create(10, -1));
  EXPECT_FALSE(OffscreenContext::create(100000, 10));
}

TEST(OffscreenContext, RepeatedCreateAndDestroyKeepsWorking) {
  for (int i = 0; i < 15; ++i) {
    auto ctx = OffscreenContext::create(48 + i, 32);
    ASSERT_TRUE(ctx) << ctx.message();
    auto r = Renderer::create(**ctx);
    ASSERT_TRUE(r) << r.message();
    auto h = (*r)->upload(quad({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {1, 0, 0, 1}));
    ASSERT_TRUE(h);
    (*r)->beginFrame(frontCamera());
    (*r)->draw(*h);
    (*r)->endFrame();
    const auto img = (*r)->readPixels();
    ASSERT_EQ(img.width, 48 + i);
    EXPECT_TRUE(isRed(px(img, img.width / 2, 16))) << "iteration " << i;
    if (i % 2) (*r)->release(*h);  // destroying a renderer frees what was not released
  }
}

TEST(OffscreenContext, TwoContextsDrawIndependently) {
  auto c1 = OffscreenContext::create(64, 48);
  auto c2 = OffscreenContext::create(80, 40);
  ASSERT_TRUE(c1 && c2);
  auto r1 = Renderer::create(**c1);
  auto r2 = Renderer::create(**c2);
  ASSERT_TRUE(r1 && r2);
  auto q1 = (*r1)->upload(quad({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {1, 0, 0, 1}));
  auto q2 = (*r2)->upload(quad({-1, 0, -1}, {1, 0, -1}, {1, 0, 1}, {-1, 0, 1}, {0, 1, 0, 1}));
  ASSERT_TRUE(q1 && q2);
  for (int frame = 0; frame < 3; ++frame) {
    (*r1)->beginFrame(frontCamera());
    (*r1)->draw(*q1);
    (*r1)->endFrame();
    (*r2)->beginFrame(frontCamera());
    (*r2)->draw(*q2);
    (*r2)->endFrame();
    const auto a = (*r1)->readPixels();
    const auto b = (*r2)->readPixels();
    EXPECT_EQ(a.width, 64);
    EXPECT_EQ(b.width, 80);
    EXPECT_TRUE(isRed(px(a, 32, 24)));
    EXPECT_TRUE(isGreen(px(b, 40, 20)));
  }
}

TEST(Renderer, MultisamplingSmoothsEdgesWhenAskedFor) {
  auto ctx = OffscreenContext::create(96, 64);
  ASSERT_TRUE(ctx);
  RendererOptions options;
  options.msaaSamples = 4;
  auto r = Renderer::create(**ctx, options);
  ASSERT_TRUE(r) << r.message();
  auto plain = Renderer::create(**ctx);
  ASSERT_TRUE(plain);
  // A tilted triangle edge: multisampling produces in-between shades, single sampling does not.
  const core::Mesh tri = [] {
    core::Mesh m = quad({-1.3f, 0, -0.9f}, {1.2f, 0, -0.4f}, {0.2f, 0, 1.1f}, {0.2f, 0, 1.1f}, {1, 1, 1, 1});
    return m;
  }();
  auto countGrey = [&](Renderer& renderer) {
    auto h = renderer.upload(tri);
    EXPECT_TRUE(h);
    renderer.beginFrame(frontCamera());
    renderer.draw(*h);
    renderer.endFrame();
    const auto img = renderer.readPixels();
    int shades = 0, white = 0;
    for (std::size_t i = 0; i < img.data.size(); i += 3) {
      if (img.data[i] > 200) ++white;
      else if (img.data[i] > 20) ++shades;
    }
    EXPECT_GT(white, 200);
    return shades;
  };
  EXPECT_GT(countGrey(**r), 20);
  EXPECT_EQ(countGrey(**plain), 0);
}
