// Whole-scene renders: a synthetic scene against a stored golden image, and a real glTF model.
#include <gtest/gtest.h>

#include <bsvr/io/Gltf.h>
#include <bsvr/io/Image.h>
#include <bsvr/render/Renderer.h>

#include <glm/gtc/matrix_transform.hpp>

#include <TestSupport.h>

#include "RenderTestUtil.h"

using namespace bsvr;
using namespace bsvr::render;
using namespace bsvr::render::testutil;

namespace {

// A unit cube centred at the origin, one texture over each face (glTF UVs, v down).
core::Mesh texturedCube() {
  core::Mesh m;
  m.name = "cube";
  const glm::vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const glm::vec3& n : normals) {
    // Two axes spanning the face, chosen so that (u, v, n) is right-handed: counter-clockwise from outside.
    const glm::vec3 u = std::abs(n.z) > 0.5f ? glm::vec3(n.z, 0, 0) : glm::vec3(-n.y, n.x, 0);
    const glm::vec3 v = glm::cross(n, u);
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    const glm::vec3 c = 0.5f * n;
    m.positions.insert(m.positions.end(), {c - 0.5f * u - 0.5f * v, c + 0.5f * u - 0.5f * v,
                                           c + 0.5f * u + 0.5f * v, c - 0.5f * u + 0.5f * v});
    m.normals.insert(m.normals.end(), 4, n);
    m.uvs.insert(m.uvs.end(), {{0, 1}, {1, 1}, {1, 0}, {0, 0}});
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  core::Texture tex;
  tex.name = "checker";
  tex.image = core::ImageU8(32, 32, 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const bool on = ((x / 8) + (y / 8)) % 2 == 0;
      const bool corner = x < 8 && y < 8;
      tex.image.at(x, y, 0) = corner ? 230 : on ? 240 : 40;
      tex.image.at(x, y, 1) = corner ? 30 : on ? 200 : 60;
      tex.image.at(x, y, 2) = corner ? 30 : on ? 120 : 160;
    }
  m.textures.push_back(tex);
  core::Material mat;
  mat.name = "checker";
  mat.baseColorTexture = 0;
  m.materials.push_back(mat);
  return m;
}

}  // namespace

TEST(Scene, SyntheticSceneMatchesGolden) {
  auto ctx = OffscreenContext::create(200, 150);
  ASSERT_TRUE(ctx) << ctx.message();
  auto r = Renderer::create(**ctx);
  ASSERT_TRUE(r) << r.message();
  Renderer& renderer = **r;

  auto cube = renderer.upload(texturedCube());
  core::Mesh ground = quad({-3, -3, 0}, {3, -3, 0}, {3, 3, 0}, {-3, 3, 0}, {0.45f, 0.6f, 0.35f, 1});
  auto groundH = renderer.upload(ground);
  core::PointCloud cloud;  // a ring of points around the cube, coloured by the height ramp
  for (int i = 0; i < 360; ++i) {
    const float a = glm::radians(float(i));
    cloud.positions.push_back({2.0f * std::cos(a), 2.0f * std::sin(a), 0.2f + 0.6f * (1 + std::sin(3 * a))});
  }
  auto cloudH = renderer.upload(cloud);
  auto axes = renderer.uploadLines({{0, 0, 0.01f}, {2.5f, 0, 0.01f}, {0, 0, 0.01f}, {0, 2.5f, 0.01f}},
                                   {{255, 0, 0, 255}, {0, 255, 0, 255}});
  ASSERT_TRUE(cube && groundH && cloudH && axes);

  Camera cam;
  cam.eye = {3.5f, -4.5f, 3.0f};
  cam.target = {0, 0, 0.5f};
  renderer.beginFrame(cam, {0.1f, 0.1f, 0.15f, 1});
  renderer.draw(*groundH);
  renderer.draw(*cube, glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 0.5f)) *
                           glm::rotate(glm::mat4(1.0f), glm::radians(20.0f), glm::vec3(0, 0, 1)));
  PointStyle style;
  style.sizePixels = 3;
  renderer.draw(*cloudH, glm::mat4(1.0f), style);
  renderer.draw(*axes);
  renderer.drawMarker({0, 0, 1.6f}, 0.3f, {255, 255, 0, 255});
  renderer.endFrame();
  EXPECT_EQ(renderer.stats().drawCalls, 5u);
  EXPECT_EQ(renderer.stats().points, 360u);
  const core::ImageU8 img = renderer.readPixels();
  // The ground is in the lower half and the sky colour (clear) in the upper corners.
  EXPECT_TRUE(px(img, 100, 140).g > px(img, 100, 140).b);
  EXPECT_LT(px(img, 3, 3).r, 30);
  test::expectMatchesGolden(img, "render/synthetic_scene.png");
}

TEST(Scene, DuckScreenshotIsYellowAndCentred) {
  BSVR_REQUIRE_EXTERNAL("models/Duck.glb");
  auto model = io::readGltf(test::externalDataDir() / "models/Duck.glb");
  ASSERT_TRUE(model) << model.message();
  const core::Mesh flat = model->flatten();
  glm::vec3 lo, hi;
  ASSERT_TRUE(flat.bounds(lo, hi));
  auto ctx = OffscreenContext::create(320, 240);
  ASSERT_TRUE(ctx);
  auto r = Renderer::create(**ctx);
  ASSERT_TRUE(r) << r.message();
  auto h = (*r)->upload(*model);
  ASSERT_TRUE(h) << h.message();
  // io::readGltf already stands glTF's y-up models up in bsvr's z-up world.
  const Camera cam = Camera::lookAtBox(lo, hi, glm::vec3(-1.0f, -0.5f, -0.35f), 320.0f / 240.0f);
  const glm::vec4 clear(0.0f, 0.0f, 0.0f, 1.0f);
  (*r)->beginFrame(cam, clear);
  (*r)->draw(*h);
  (*r)->endFrame();
  const core::ImageU8 img = (*r)->readPixels();
  ASSERT_TRUE(io::writePng(img, test::scratchDir() / "duck.png"));

  int covered = 0, yellow = 0;
  double cx = 0, cy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb c = px(img, x, y);
      if (c.r + c.g + c.b == 0) continue;
      ++covered;
      cx += x;
      cy += y;
      if (c.r > c.b + 40 && c.g > c.b + 20) ++yellow;
    }
  ASSERT_GT(covered, 0);
  const double share = double(covered) / img.pixelCount();
  EXPECT_GT(share, 0.15);
  EXPECT_LT(share, 0.85);
  EXPECT_GT(double(yellow) / covered, 0.7);
  EXPECT_NEAR(cx / covered, 160.0, 40.0);
  EXPECT_NEAR(cy / covered, 120.0, 40.0);
}
