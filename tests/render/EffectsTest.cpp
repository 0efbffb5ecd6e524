// Fire and smoke effects checked against what they promise, not against a golden image: the smoke
// layer's Beer-Lambert opacity along every pixel's ray (recomputed here in double from the same
// camera and the scene's own depth), and the flame's extent, colour, flicker and occlusion.
#include <gtest/gtest.h>

#include <bsvr/render/Renderer.h>
#include <bsvr/render/Window.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "RenderTestUtil.h"

using namespace bsvr;
using namespace bsvr::render;
using namespace bsvr::render::testutil;

namespace {

constexpr int kW = 160, kH = 120;

struct EffectsFixture : ::testing::Test {
  std::unique_ptr<OffscreenContext> ctx;
  std::unique_ptr<Renderer> renderer;
  Camera cam;

  void SetUp() override {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    auto c = OffscreenContext::create(kW, kH);
    ASSERT_TRUE(c) << c.message();
    ctx = std::move(*c);
    auto r = Renderer::create(*ctx);
    ASSERT_TRUE(r) << r.message();
    renderer = std::move(*r);
  }
  // A quad in the plane y = y0 facing -y, spanning [x0,x1] x [z0,z1].
  MeshHandle wall(float x0, float x1, float z0, float z1, float y0, glm::vec4 color) {
    auto h = renderer->upload(quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, color));
    EXPECT_TRUE(h) << h.message();
    return h ? *h : MeshHandle{};
  }
};

// The length of pixel (i, j)'s view ray inside the box, up to the scene depth (readDepth(): metres
// along the optical axis, 0 = nothing), in double.
double rayLengthInBox(const Camera& cam, int i, int j, const glm::dvec3& lo, const glm::dvec3& hi, float sceneDepth) {
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cam.viewProjection(float(kW) / float(kH))));
  const glm::dvec2 ndc((i + 0.5) / kW * 2.0 - 1.0, 1.0 - (j + 0.5) / kH * 2.0);
  const auto unproject = [&](double z) {
    const glm::dvec4 p = inv * glm::dvec4(ndc, z, 1.0);
    return glm::dvec3(p) / p.w;
  };
  const glm::dvec3 origin(cam.eye);
  const glm::dvec3 dir = glm::normalize(unproject(1.0) - origin);
  double enter = 0.0, exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-15) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return 0.0;
      continue;
    }
    double t0 = (lo[a] - origin[a]) / dir[a], t1 = (hi[a] - origin[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    enter = std::max(enter, t0);
    exit = std::min(exit, t1);
  }
  if (sceneDepth > 0.0f) exit = std::min(exit, sceneDepth / glm::dot(dir, glm::dvec3(cam.forward())));
  return std::max(exit - enter, 0.0);
}

// Every pixel of `smoky` equals mix(plain, colour, 1 - exp(-K L)) within 3/255; returns the largest
// opacity seen so that a test can tell the layer was actually in view.
double expectBeerLambert(const Camera& cam, const core::ImageU8& plain, const core::ImageF& depth,
                         const core::ImageU8& smoky, const SmokeLayerStyle& s) {
  double maxOpacity = 0.0;
  int bad = 0;
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      const double L = rayLengthInBox(cam, i, j, s.boxMin, s.boxMax, depth.at(i, j));
      const double a = 1.0 - std::exp(-double(s.extinction) * L);
      maxOpacity = std::max(maxOpacity, a);
      for (int c = 0; c < 3; ++c) {
        const double expected = plain.at(i, j, c) + (s.color[c] * 255.0 - plain.at(i, j, c)) * a;
        if (std::abs(smoky.at(i, j, c) - expected) > 3.0 && bad++ < 5)
          ADD_FAILURE() << "pixel " << i << "," << j << " channel " << c << ": " << int(smoky.at(i, j, c))
                        << " expected " << expected << " (L " << L << ", opacity " << a << ")";
      }
    }
  EXPECT_EQ(bad, 0);
  return maxOpacity;
}

}  // namespace

// ---------------------------------------------------------------------------------------- smoke

TEST_F(EffectsFixture, SmokeOpacityIsBeerLambertAlongTheRay) {
  cam.eye = {0, -5, 1.5f};
  cam.target = {0, 0, 1.5f};
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.2f, 0.7f, 0.3f, 1});
  SmokeLayerStyle s;
  s.boxMin = {-10, -1, 1};
  s.boxMax = {10, 1, 3};
  s.extinction = 0.5f;
  s.color = {0.25f, 0.22f, 0.2f};

  renderer->beginFrame(cam, {0.8f, 0.85f, 0.9f, 1});
  renderer->draw(back);
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  const auto depth = renderer->readDepth();

  renderer->beginFrame(cam, {0.8f, 0.85f, 0.9f, 1});
  renderer->draw(back);
  renderer->drawSmokeLayer(s);
  renderer->endFrame();
  const auto smoky = renderer->readPixels();
  EXPECT_GT(expectBeerLambert(cam, plain, depth, smoky, s), 0.6);

  // The centre ray runs along +y through 2 m of smoke: opacity 1 - e^-1 = 0.632.
  const double a = 1.0 - std::exp(-0.5 * 2.0);
  const Rgb p = px(plain, kW / 2, kH / 2), q = px(smoky, kW / 2, kH / 2);
  EXPECT_NEAR(q.r, p.r + (0.25 * 255 - p.r) * a, 3.0);
  EXPECT_NEAR(q.g, p.g + (0.22 * 255 - p.g) * a, 3.0);
  // Below the layer (z < 1 near the bottom of the image) nothing changes.
  EXPECT_EQ(smoky.at(kW / 2, kH - 2, 1), plain.at(kW / 2, kH - 2, 1));
}

TEST_F(EffectsFixture, AWallInsideTheLayerShortensTheRay) {
  cam.eye = {0, -5, 1.5f};
  cam.target = {0, 0, 1.5f};
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.2f, 0.7f, 0.3f, 1});
  const MeshHandle middle = wall(-20, 0.5f, -20, 20, 0.0f, {0.9f, 0.9f, 0.9f, 1});  // half-way through the box
  SmokeLayerStyle s;
  s.boxMin = {-10, -1, 1};
  s.boxMax = {10, 1, 3};
  s.extinction = 0.8f;

  const auto frame = [&](bool smoke) {
    renderer->beginFrame(cam, {0, 0, 0, 1});
    renderer->draw(back);
    renderer->draw(middle);
    if (smoke) renderer->drawSmokeLayer(s);
    renderer->endFrame();
  };
  frame(false);
  const auto plain = renderer->readPixels();
  const auto depth = renderer->readDepth();
  frame(true);
  const auto smoky = renderer->readPixels();
  expectBeerLambert(cam, plain, depth, smoky, s);

  // The centre ray meets the wall after 1 m of smoke; a ray further right (no wall) crosses the whole
  // 2 m of the box at its angle, 2 / cos(angle).
  const double aHalf = 1.0 - std::exp(-0.8 * 1.0);
  const Rgb p = px(plain, kW / 2, kH / 2), q = px(smoky, kW / 2, kH / 2);
  EXPECT_NEAR(q.r, p.r + (s.color.r * 255 - p.r) * aHalf, 3.0);
  EXPECT_NEAR(rayLengthInBox(cam, kW / 2, kH / 2, s.boxMin, s.boxMax, depth.at(kW / 2, kH / 2)), 1.0, 1e-3);
  const double tanX = ((kW - 10 + 0.5) / kW * 2.0 - 1.0) * std::tan(glm::radians(30.0)) * kW / kH;
  const double lRight = 2.0 * std::sqrt(1.0 + tanX * tanX);
  EXPECT_NEAR(rayLengthInBox(cam, kW - 10, kH / 2, s.boxMin, s.boxMax, depth.at(kW - 10, kH / 2)), lRight, 0.01);
  const double aRight = 1.0 - std::exp(-0.8 * lRight);
  const Rgb pr = px(plain, kW - 10, kH / 2), qr = px(smoky, kW - 10, kH / 2);
  EXPECT_NEAR(qr.g, pr.g + (s.color.g * 255 - pr.g) * aRight, 3.0);
}

TEST_F(EffectsFixture, ZeroExtinctionLeavesTheImageUnchanged) {
  cam.eye = {0, -5, 1.5f};
  cam.target = {0, 0, 1.5f};
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.2f, 0.7f, 0.3f, 1});
  SmokeLayerStyle s;
  s.boxMin = {-10, -1, 1};
  s.boxMax = {10, 1, 3};
  s.extinction = 0.0f;
  renderer->beginFrame(cam, {0.3f, 0.1f, 0.6f, 1});
  renderer->draw(back);
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  renderer->beginFrame(cam, {0.3f, 0.1f, 0.6f, 1});
  renderer->draw(back);
  renderer->drawSmokeLayer(s);
  renderer->endFrame();
  EXPECT_EQ(renderer->readPixels().data, plain.data);
}

TEST_F(EffectsFixture, SmokeSeenFromInsideTheLayer) {
  cam.eye = {0.3f, -0.5f, 2.0f};
  cam.target = {0.1f, 1.0f, 2.3f};
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.8f, 0.3f, 0.1f, 1});
  SmokeLayerStyle s;
  s.boxMin = {-4, -1, 1};
  s.boxMax = {4, 1, 3};
  s.extinction = 1.2f;
  s.color = {0.1f, 0.1f, 0.1f};
  renderer->beginFrame(cam, {0.9f, 0.9f, 0.9f, 1});
  renderer->draw(back);
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  const auto depth = renderer->readDepth();
  renderer->beginFrame(cam, {0.9f, 0.9f, 0.9f, 1});
  renderer->draw(back);
  renderer->drawSmokeLayer(s);
  renderer->endFrame();
  const auto smoky = renderer->readPixels();
  // From inside, every ray has some smoke: at least the way out of the 2 m thick box.
  EXPECT_GT(expectBeerLambert(cam, plain, depth, smoky, s), 0.8);
  for (int j = 0; j < kH; j += 7)
    for (int i = 0; i < kW; i += 7) EXPECT_GT(rayLengthInBox(cam, i, j, s.boxMin, s.boxMax, depth.at(i, j)), 0.1);
}

TEST_F(EffectsFixture, SmokeWithMultisamplingAndAnOrthographicCamera) {
  renderer.reset();
  RendererOptions o;
  o.msaaSamples = 4;
  auto r = Renderer::create(*ctx, o);
  ASSERT_TRUE(r) << r.message();
  renderer = std::move(*r);
  cam.eye = {0, -5, 1.5f};
  cam.target = {0, 0, 1.5f};
  cam.orthographic = true;
  cam.orthoHeight = 4.0f;
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.2f, 0.7f, 0.3f, 1});
  SmokeLayerStyle s;
  s.boxMin = {-10, -1, 1};
  s.boxMax = {10, 0.5f, 3};
  s.extinction = 0.4f;
  renderer->beginFrame(cam, {0, 0, 0, 1});
  renderer->draw(back);
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  renderer->beginFrame(cam, {0, 0, 0, 1});
  renderer->draw(back);
  renderer->drawSmokeLayer(s);
  renderer->endFrame();
  const auto smoky = renderer->readPixels();
  // Orthographic rays are all parallel to +y: 1.5 m of smoke wherever 1 < z < 3 (the upper half).
  const double a = 1.0 - std::exp(-0.4 * 1.5);
  for (int i = 5; i < kW; i += 30) {
    EXPECT_NEAR(smoky.at(i, kH / 4, 0), plain.at(i, kH / 4, 0) + (0.2 * 255 - plain.at(i, kH / 4, 0)) * a, 3.0);
    EXPECT_EQ(smoky.at(i, kH - 5, 0), plain.at(i, kH - 5, 0));  // z < 0.5: below the layer
  }
}

// ---------------------------------------------------------------------------------------- flames

namespace {
FlameStyle testFlame(float time) {
  FlameStyle f;
  f.position = {0, 0, 0};
  f.height = 1.6f;
  f.radius = 0.4f;
  f.time = time;
  return f;
}
}  // namespace

TEST_F(EffectsFixture, FlameIsWarmAndBrightInsideItsExtentAndTouchesNothingOutside) {
  cam.eye = {0, -4, 1.0f};
  cam.target = {0, 0, 0.9f};
  const FlameStyle f = testFlame(1.25f);
  renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
  renderer->drawFlame(f);
  renderer->endFrame();
  const auto img = renderer->readPixels();

  // The promised extent: the cylinder (radius, height) above the base, bounded by its box.
  float x0 = kW, x1 = 0, y0 = kH, y1 = 0;
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 corner = f.position + glm::vec3((c & 1) ? f.radius : -f.radius, (c & 2) ? f.radius : -f.radius,
                                                    (c & 4) ? f.height : 0.0f);
    glm::vec3 p;
    ASSERT_TRUE(cam.worldToPixel(corner, kW, kH, p));
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  int changed = 0, inside = 0;
  double sr = 0, sg = 0, sb = 0;
  int maxR = 0;
  for (int j = 0; j < kH; ++j)
    for (int i = 0; i < kW; ++i) {
      const Rgb a = px(img, i, j), b = px(plain, i, j);
      const bool in = i + 1 >= x0 && i <= x1 && j + 1 >= y0 && j <= y1;
      inside += in;
      if (!in) {
        EXPECT_TRUE(a.r == b.r && a.g == b.g && a.b == b.b) << "pixel " << i << "," << j << " outside the flame";
        continue;
      }
      if (a.r + a.g + a.b < b.r + b.g + b.b + 30) continue;  // barely touched
      ++changed;
      EXPECT_TRUE(a.r >= a.g && a.g >= a.b) << "pixel " << i << "," << j << ": " << a.r << " " << a.g << " " << a.b;
      sr += a.r, sg += a.g, sb += a.b;
      maxR = std::max(maxR, a.r);
    }
  ASSERT_GT(changed, inside / 5) << "the flame covers too little of its extent";
  EXPECT_GT(sr / changed, sg / changed + 10);
  EXPECT_GT(sg / changed, sb / changed + 10);
  EXPECT_GT(maxR, 220);
  // The bright core sits in the lower part of the flame, on its axis.
  glm::vec3 core;
  ASSERT_TRUE(cam.worldToPixel(f.position + glm::vec3(0, 0, 0.3f * f.height), kW, kH, core));
  const Rgb c = px(img, int(core.x), int(core.y));
  EXPECT_GT(c.r, 200);
  EXPECT_GT(c.g, 100);
}

TEST_F(EffectsFixture, FlameFlickersDeterministically) {
  cam.eye = {0, -4, 1.0f};
  cam.target = {0, 0, 0.9f};
  const auto shot = [&](float t, std::uint32_t seed = 1) {
    FlameStyle f = testFlame(t);
    f.seed = seed;
    renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
    renderer->drawFlame(f);
    renderer->endFrame();
    return renderer->readPixels();
  };
  const auto a = shot(2.0f), b = shot(2.0f), c = shot(2.15f), d = shot(2.0f, 7);
  EXPECT_EQ(a.data, b.data);
  const auto differing = [](const core::ImageU8& x, const core::ImageU8& y) {
    int n = 0;
    for (std::size_t k = 0; k < x.data.size(); k += 3)
      n += std::abs(x.data[k] - y.data[k]) + std::abs(x.data[k + 1] - y.data[k + 1]) > 20;
    return n;
  };
  EXPECT_GT(differing(a, c), 100) << "no flicker between t = 2.0 s and 2.15 s";
  EXPECT_GT(differing(a, d), 100) << "another seed should give another particle set";
}

TEST_F(EffectsFixture, FlameIsDepthTestedAndWritesNoDepth) {
  cam.eye = {0, -4, 1.0f};
  cam.target = {0, 0, 0.9f};
  const MeshHandle front = wall(-5, 5, -5, 5, -1.0f, {0.3f, 0.3f, 0.8f, 1});
  const MeshHandle behind = wall(-5, 5, -5, 5, 1.0f, {0.3f, 0.3f, 0.8f, 1});
  const auto shot = [&](MeshHandle w, bool flame) {
    renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
    renderer->draw(w);
    if (flame) renderer->drawFlame(testFlame(0.5f));
    renderer->endFrame();
  };
  shot(front, false);
  const auto frontOnly = renderer->readPixels();
  const auto frontDepth = renderer->readDepth();
  shot(front, true);
  EXPECT_EQ(renderer->readPixels().data, frontOnly.data) << "an opaque wall in front must hide the fire";
  EXPECT_EQ(renderer->readDepth().data, frontDepth.data);

  shot(behind, false);
  const auto behindOnly = renderer->readPixels();
  const auto behindDepth = renderer->readDepth();
  shot(behind, true);
  EXPECT_NE(renderer->readPixels().data, behindOnly.data) << "a wall behind must not hide the fire";
  EXPECT_EQ(renderer->readDepth().data, behindDepth.data) << "flames must not write depth";
}

TEST_F(EffectsFixture, NoFireDrawsNothing) {
  cam.eye = {0, -4, 1.0f};
  cam.target = {0, 0, 0.9f};
  renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
  renderer->endFrame();
  const auto plain = renderer->readPixels();
  for (int k = 0; k < 3; ++k) {
    FlameStyle f = testFlame(1.0f);
    (k == 0 ? f.height : k == 1 ? f.radius : f.intensity) = 0.0f;
    renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
    renderer->drawFlame(f);
    renderer->endFrame();
    EXPECT_EQ(renderer->readPixels().data, plain.data) << k;
  }
}

TEST_F(EffectsFixture, NonsenseEffectParametersAreProgrammerErrors) {
  cam.eye = {0, -4, 1.0f};
  renderer->beginFrame(cam);
  FlameStyle nanPos = testFlame(0);
  nanPos.position.x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_DEATH(renderer->drawFlame(nanPos), "drawFlame.*not finite");
  FlameStyle negative = testFlame(0);
  negative.height = -1.0f;
  EXPECT_DEATH(renderer->drawFlame(negative), "drawFlame.*height");
  SmokeLayerStyle s;
  s.boxMax = {1, 1, 1};
  s.extinction = -0.1f;
  EXPECT_DEATH(renderer->drawSmokeLayer(s), "drawSmokeLayer.*extinction");
  s.extinction = 1.0f;
  s.boxMin.z = std::numeric_limits<float>::infinity();
  EXPECT_DEATH(renderer->drawSmokeLayer(s), "drawSmokeLayer.*not finite");
  renderer->endFrame();
}

// Runs only with a display (e.g. under xvfb-run): the same effects through a GLFW window's default
// framebuffer (whose depth buffer is copied from GLX's instead of OSMesa's).
TEST_F(EffectsFixture, EffectsInAWindowWhenADisplayExists) {
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display) GTEST_SKIP() << "no DISPLAY (run under xvfb-run to exercise GLFW windows)";
  WindowOptions options;
  options.visible = false;
  options.vsync = false;
  auto w = Window::create("bsvr fx test", kW, kH, options);
  ASSERT_TRUE(w) << w.message();
  ASSERT_EQ((*w)->width(), kW);
  ASSERT_EQ((*w)->height(), kH);
  renderer.reset();
  auto r = Renderer::create(**w);
  ASSERT_TRUE(r) << r.message();
  renderer = std::move(*r);

  cam.eye = {0, -5, 1.5f};
  cam.target = {0, 0, 1.5f};
  const MeshHandle back = wall(-20, 20, -20, 20, 3.0f, {0.2f, 0.7f, 0.3f, 1});
  const MeshHandle middle = wall(-20, 0.5f, -20, 20, 0.0f, {0.9f, 0.9f, 0.9f, 1});
  SmokeLayerStyle s;
  s.boxMin = {-10, -1, 1};
  s.boxMax = {10, 1, 3};
  s.extinction = 0.8f;
  const auto frame = [&](bool effects) {
    renderer->beginFrame(cam, {0, 0, 0, 1});
    renderer->draw(back);
    renderer->draw(middle);
    if (effects) renderer->drawSmokeLayer(s);
    renderer->endFrame();
  };
  frame(false);
  const auto plain = renderer->readPixels();
  const auto depth = renderer->readDepth();
  frame(true);
  const auto smoky = renderer->readPixels();
  expectBeerLambert(cam, plain, depth, smoky, s);

  renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
  renderer->endFrame();
  const auto dark = renderer->readPixels();
  renderer->beginFrame(cam, {0.1f, 0.1f, 0.1f, 1});
  renderer->drawFlame(testFlame(0.5f));
  renderer->endFrame();
  const auto fire = renderer->readPixels();
  glm::vec3 core;
  ASSERT_TRUE(cam.worldToPixel(glm::vec3(0, 0, 0.5f), kW, kH, core));
  const Rgb c = px(fire, int(core.x), int(core.y));
  EXPECT_GT(c.r, 150);
  EXPECT_TRUE(c.r > c.g && c.g > c.b) << c.r << " " << c.g << " " << c.b;
  for (int i = 0; i < kW; i += 8) EXPECT_EQ(px(fire, i, 3).g, px(dark, i, 3).g) << "above the flame, column " << i;
  renderer.reset();  // before the window goes
}
