#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/Features.h"

namespace bsvr::mapping {
namespace {

// Random overlapping rectangles in random colours: corners everywhere, no repetitive pattern.
core::ImageU8 texture(int w, int h, unsigned seed) {
  core::ImageU8 img(w, h, 3, 128);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> px(0, w - 1), py(0, h - 1), size(4, 40), colour(0, 255);
  for (int r = 0; r < 1500; ++r) {
    const int x0 = px(rng), y0 = py(rng), sw = size(rng), sh = size(rng);
    const int c[3] = {colour(rng), colour(rng), colour(rng)};
    for (int y = y0; y < std::min(h, y0 + sh); ++y)
      for (int x = x0; x < std::min(w, x0 + sw); ++x)
        for (int k = 0; k < 3; ++k) img.at(x, y, k) = static_cast<std::uint8_t>(c[k]);
  }
  return img;
}

core::ImageU8 shifted(const core::ImageU8& src, int dx, int dy) {
  core::ImageU8 out(src.width, src.height, 3, 128);
  for (int y = 0; y < src.height; ++y)
    for (int x = 0; x < src.width; ++x) {
      const int sx = x - dx, sy = y - dy;
      if (sx < 0 || sy < 0 || sx >= src.width || sy >= src.height) continue;
      for (int k = 0; k < 3; ++k) out.at(x, y, k) = src.at(sx, sy, k);
    }
  return out;
}

const core::CameraIntrinsics kCam = core::CameraIntrinsics::pinhole(640, 480, 525.0, 525.0, 319.5, 239.5);

TEST(Features, MatchesAShiftedCopyWithTheRightShift) {
  const core::ImageU8 a = texture(640, 480, 3);
  const int dx = 17, dy = -9;
  const core::ImageU8 b = shifted(a, dx, dy);
  const DepthFrame depth = prepareDepthFrame(core::ImageF(640, 480, 1, 2.0f), kCam);
  const auto fa = extractFeatures(a, depth), fb = extractFeatures(b, depth);
  ASSERT_GT(fa.size(), 500u);
  ASSERT_GT(fb.size(), 500u);
  for (const Feature& f : fa) EXPECT_FLOAT_EQ(f.point.z, 2.0f);
  const auto matches = matchFeatures(fa, fb);
  ASSERT_GT(matches.size(), 200u);
  // Keypoints found on coarse pyramid levels are located to about their level's scale (up to 3.6 px
  // at level 7), so "right" allows 3 px; the median shift is exact.
  int right = 0, wrong = 0;
  std::vector<float> sx, sy;
  for (const auto& [i, j] : matches) {
    const glm::vec2 d = fb[j].pixel - fa[i].pixel;
    const float e = std::hypot(d.x - dx, d.y - dy);
    right += e < 3.0f ? 1 : 0;
    wrong += e > 10.0f ? 1 : 0;
    sx.push_back(d.x);
    sy.push_back(d.y);
  }
  EXPECT_GT(right, static_cast<int>(0.95 * matches.size())) << right << " of " << matches.size();
  EXPECT_LT(wrong, static_cast<int>(0.01 * matches.size()) + 1);
  std::nth_element(sx.begin(), sx.begin() + sx.size() / 2, sx.end());
  std::nth_element(sy.begin(), sy.begin() + sy.size() / 2, sy.end());
  EXPECT_NEAR(sx[sx.size() / 2], dx, 0.25);
  EXPECT_NEAR(sy[sy.size() / 2], dy, 0.25);
  // Mutual: no feature of b is matched twice.
  std::vector<int> used(fb.size(), 0);
  for (const auto& m : matches) EXPECT_EQ(used[m.second]++, 0);
}

TEST(Features, KeepsOnlyKeypointsWithUsableDepth) {
  const core::ImageU8 a = texture(640, 480, 5);
  core::ImageF d(640, 480, 1, 2.0f);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 320; ++x) d.at(x, y) = 0.0f;  // left half without depth
  const DepthFrame depth = prepareDepthFrame(d, kCam);
  const auto f = extractFeatures(a, depth);
  ASSERT_GT(f.size(), 100u);
  for (const Feature& ft : f) {
    EXPECT_GE(ft.pixel.x, 321.5f);  // the boundary (2 px) is dropped too
    const int x = static_cast<int>(std::lround(ft.pixel.x)), y = static_cast<int>(std::lround(ft.pixel.y));
    EXPECT_EQ(ft.point, depth.points[depth.index(x, y)]);
  }
}

TEST(Features, DifferentImagesGiveFewMatches) {
  const DepthFrame depth = prepareDepthFrame(core::ImageF(640, 480, 1, 2.0f), kCam);
  const auto fa = extractFeatures(texture(640, 480, 11), depth), fb = extractFeatures(texture(640, 480, 12), depth);
  ASSERT_GT(fa.size(), 500u);
  EXPECT_LT(matchFeatures(fa, fb).size(), fa.size() / 20);
  EXPECT_TRUE(matchFeatures(fa, {}).empty());
}

}  // namespace
}  // namespace bsvr::mapping
