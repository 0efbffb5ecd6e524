// Colour from panoramas: the nearest panorama that sees a point colours it, points hidden behind
// nearer surfaces keep their RGB-D colour, and unreadable panoramas are skipped with a warning.
#include <gtest/gtest.h>

#include <fstream>

#include "TestSupport.h"
#include "bsvr/core/Equirectangular.h"
#include "bsvr/io/Image.h"
#include "bsvr/mapping/mapper/PanoramaColouring.h"

using namespace bsvr;
namespace fs = std::filesystem;

namespace {
// Every pixel encodes its column and row (r = u mod 256, g = v mod 256), b identifies the panorama.
core::ImageU8 codedPanorama(int w, std::uint8_t id) {
  core::ImageU8 img(w, w / 2, 3, 0);
  for (int v = 0; v < w / 2; ++v)
    for (int u = 0; u < w; ++u) {
      img.at(u, v, 0) = static_cast<std::uint8_t>(u % 256);
      img.at(u, v, 1) = static_cast<std::uint8_t>(v % 256);
      img.at(u, v, 2) = id;
    }
  return img;
}
}  // namespace

TEST(PanoramaColouring, NearestUnoccludedPanoramaColoursEachPoint) {
  const fs::path dir = test::scratchDir();
  const int w = 2048;
  ASSERT_TRUE(io::writePng(codedPanorama(w, 200), dir / "a.png"));
  ASSERT_TRUE(io::writePng(codedPanorama(w, 50), dir / "b.png"));
  std::ofstream(dir / "broken.png") << "not an image";
  // A small near plate at x = 1 (0.4 m square) in front of a wide far wall at x = 3 (2 m square),
  // 1 cm apart; panorama a at the origin, b 1 m behind it.
  core::PointCloud cloud;
  enum Kind { Near, FarShadow, FarOpen };
  std::vector<Kind> kind;
  for (double y = -0.2; y <= 0.2001; y += 0.01)
    for (double z = -0.2; z <= 0.2001; z += 0.01) {
      cloud.positions.emplace_back(1.0f, static_cast<float>(y), static_cast<float>(z));
      kind.push_back(Near);
    }
  for (double y = -1.0; y <= 1.0001; y += 0.01)
    for (double z = -1.0; z <= 1.0001; z += 0.01) {
      cloud.positions.emplace_back(3.0f, static_cast<float>(y), static_cast<float>(z));
      // The plate's shadow from a spans |y|, |z| < 0.6 at x = 3; keep a margin of a few cm.
      const bool shadow = std::abs(y) < 0.55 && std::abs(z) < 0.55;
      const bool open = std::abs(y) > 0.7 || std::abs(z) > 0.7;
      kind.push_back(shadow ? FarShadow : open ? FarOpen : static_cast<Kind>(-1));
    }
  cloud.colors.assign(cloud.size(), glm::u8vec3(10, 10, 10));
  std::vector<mapping::PanoramaView> views = {
      {0.0, dir / "a.png", core::Pose::identity()},
      {1.0, dir / "b.png", core::Pose::fromXYYaw(-1.0, 0.0, 0.0)},
      {2.0, dir / "broken.png", core::Pose::fromXYYaw(0.5, 0.0, 0.0)},
  };
  core::SilentProgress progress;
  auto r = mapping::colourFromPanoramas(cloud, views, {}, progress);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->panoramasUsed, 2u);
  ASSERT_EQ(r->warnings.size(), 1u);
  EXPECT_NE(r->warnings[0].find("broken.png"), std::string::npos) << r->warnings[0];
  std::size_t nearOk = 0, nearN = 0, shadowKept = 0, shadowN = 0, openOk = 0, openN = 0;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const glm::u8vec3 c = cloud.colors[i];
    const glm::dvec2 px = core::equirectPixel(glm::dvec3(cloud.positions[i]), w, w / 2);
    const bool fromA = c.b == 200 && c.r == static_cast<int>(px.x) % 256 && c.g == static_cast<int>(px.y) % 256;
    if (kind[i] == Near) {
      ++nearN;
      nearOk += fromA;
    } else if (kind[i] == FarShadow) {
      ++shadowN;
      shadowKept += c == glm::u8vec3(10, 10, 10) || c.b == 50;  // hidden from a (b sees some of it)
    } else if (kind[i] == FarOpen) {
      ++openN;
      openOk += fromA;
    }
  }
  EXPECT_EQ(nearOk, nearN);
  EXPECT_EQ(shadowKept, shadowN);
  EXPECT_GT(static_cast<double>(openOk) / openN, 0.99);
  EXPECT_EQ(r->fromPanorama + r->fromRgbd, cloud.size());
}
