// The sample building rendered offscreen from fixed cameras: compared with stored golden images
// (tests/golden/building/, rewritten with BSVR_UPDATE_GOLDEN=1), plus checks a wrong golden cannot
// hide: outside the building's footprint the top view shows only the background, inside it shows
// the building.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "TestSupport.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/io/Image.h"
#include "bsvr/render/Context.h"
#include "bsvr/render/Renderer.h"

namespace fs = std::filesystem;
using namespace bsvr;

namespace {
const glm::vec4 kBackground(0.0f, 0.0f, 1.0f, 1.0f);  // pure blue: nothing in the building is

struct Fixture {
  building::GeneratedBuilding building;
  std::unique_ptr<render::OffscreenContext> context;
  std::unique_ptr<render::Renderer> renderer;
  render::ModelHandle model;
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    auto desc = building::readDescription(test::sourceDir() / "assets/buildings/office");
    EXPECT_TRUE(desc) << desc.message();
    core::SilentProgress progress;
    auto gen = building::generate(*desc, {}, progress);
    EXPECT_TRUE(gen) << gen.message();
    x.building = std::move(*gen);
    auto ctx = render::OffscreenContext::create(256, 192);
    EXPECT_TRUE(ctx) << ctx.message();
    x.context = std::move(*ctx);
    auto r = render::Renderer::create(*x.context);
    EXPECT_TRUE(r) << r.message();
    x.renderer = std::move(*r);
    auto m = x.renderer->upload(x.building.truth);
    EXPECT_TRUE(m) << m.message();
    x.model = *m;
    return x;
  }();
  return f;
}

core::ImageU8 renderView(const render::Camera& camera) {
  Fixture& f = fixture();
  f.renderer->beginFrame(camera, kBackground);
  f.renderer->draw(f.model);
  f.renderer->endFrame();
  return f.renderer->readPixels();
}

bool isBackground(const core::ImageU8& img, int x, int y) {
  return img.at(x, y, 0) < 8 && img.at(x, y, 1) < 8 && img.at(x, y, 2) > 247;
}
}  // namespace

TEST(BuildingRender, TopViewGoldenAndFootprint) {
  Fixture& f = fixture();
  const glm::vec3 lo(f.building.boundsMin), hi(f.building.boundsMax);
  const render::Camera camera = render::Camera::topDown(lo, hi, 256.0f / 192.0f);
  const core::ImageU8 img = renderView(camera);
  // llvmpipe is deterministic on one machine; allow small differences across Mesa builds.
  test::expectMatchesGolden(img, "building/top.png", {2.0, 0.01, 24});

  int inside = 0, insideBuilding = 0, outside = 0, outsideBackground = 0;
  for (int y = 0; y < img.height; y += 2)
    for (int x = 0; x < img.width; x += 2) {
      // Back-project the pixel centre onto the floor plane through the orthographic camera.
      glm::vec3 corner0, corner1;
      camera.worldToPixel(glm::vec3(lo.x, lo.y, 0.0f), img.width, img.height, corner0);
      camera.worldToPixel(glm::vec3(hi.x, hi.y, 0.0f), img.width, img.height, corner1);
      const float px = x + 0.5f, py = y + 0.5f;
      const float margin = 2.0f;
      const bool in = px > std::min(corner0.x, corner1.x) + margin && px < std::max(corner0.x, corner1.x) - margin &&
                      py > std::min(corner0.y, corner1.y) + margin && py < std::max(corner0.y, corner1.y) - margin;
      const bool out = px < std::min(corner0.x, corner1.x) - margin || px > std::max(corner0.x, corner1.x) + margin ||
                       py < std::min(corner0.y, corner1.y) - margin || py > std::max(corner0.y, corner1.y) + margin;
      if (in) {
        ++inside;
        if (!isBackground(img, x, y)) ++insideBuilding;
      } else if (out) {
        ++outside;
        if (isBackground(img, x, y)) ++outsideBackground;
      }
    }
  ASSERT_GT(inside, 1000);
  EXPECT_EQ(outsideBackground, outside) << "something drawn outside the building's footprint";
  // The footprint is a rectangle only if the building is; the sample office is one.
  EXPECT_GT(insideBuilding, 0.97 * inside) << "the ceiling must be culled and the floor visible from above";
}

TEST(BuildingRender, EyeLevelViewsGolden) {
  Fixture& f = fixture();
  ASSERT_GE(f.building.rooms.size(), 2u);
  int n = 0;
  for (const building::RoomInfo& room : f.building.rooms) {
    if (n >= 3) break;
    render::Camera c;
    const glm::dvec2 inset = glm::min(glm::dvec2(0.45), 0.25 * (room.max - room.min));
    c.eye = glm::vec3(glm::vec2(room.min + inset), 1.6f);
    c.target = glm::vec3(glm::vec2(room.max - inset), 1.1f);
    c.fovYDegrees = 70.0f;
    c.farPlane = 100.0f;
    const core::ImageU8 img = renderView(c);
    // Inside a closed room nothing shows the background.
    int background = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) background += isBackground(img, x, y);
    EXPECT_LT(background, img.width * img.height / 50) << room.name << ": looking through walls or a missing ceiling";
    test::expectMatchesGolden(img, "building/room_" + room.name + ".png", {2.0, 0.01, 24});
    ++n;
  }
}
