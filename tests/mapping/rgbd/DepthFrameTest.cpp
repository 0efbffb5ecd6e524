#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <ctime>
#include <numbers>

#include "SyntheticDepth.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/Recording.h"

namespace bsvr::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

core::ImageF constantDepth(int w, int h, float d) { return core::ImageF(w, h, 1, d); }

TEST(DepthFrame, PointsAreUnprojectedPixels) {
  const auto k = core::CameraIntrinsics::pinhole(64, 48, 60.0, 62.0, 31.0, 23.0);
  const DepthFrame f = prepareDepthFrame(constantDepth(64, 48, 2.0f), k);
  ASSERT_EQ(f.points.size(), 64u * 48u);
  const glm::vec3 p = f.points[f.index(10, 40)];
  EXPECT_NEAR(p.x, (10 - 31.0) / 60.0 * 2.0, 1e-5);
  EXPECT_NEAR(p.y, (40 - 23.0) / 62.0 * 2.0, 1e-5);
  EXPECT_FLOAT_EQ(p.z, 2.0f);
  // A fronto-parallel plane: every pixel usable (the image edge is not a depth boundary), normal -z.
  EXPECT_EQ(f.usableCount, f.points.size());
  for (const glm::vec3& n : f.normals) EXPECT_NEAR(n.z, -1.0f, 1e-5);
}

TEST(DepthFrame, OutOfRangeAndMissingDepthAreNotUsable) {
  const auto k = core::CameraIntrinsics::pinhole(32, 32, 30.0, 30.0, 15.5, 15.5);
  core::ImageF d = constantDepth(32, 32, 1.0f);
  d.at(5, 5) = 0.0f;
  d.at(20, 5) = std::numeric_limits<float>::quiet_NaN();
  d.at(5, 20) = 0.1f;   // below minDepth
  d.at(20, 20) = 9.0f;  // beyond maxDepth
  const DepthFrame f = prepareDepthFrame(d, k);
  for (auto [x, y] : {std::pair{5, 5}, {20, 5}, {5, 20}, {20, 20}}) {
    EXPECT_TRUE(std::isnan(f.points[f.index(x, y)].x)) << x << "," << y;
    EXPECT_FALSE(f.usable[f.index(x, y)]);
    // Neighbours of a hole are boundaries (their neighbour has no depth), beyond the radius they are not.
    EXPECT_FALSE(f.usable[f.index(x + 2, y)]);
    EXPECT_FALSE(f.usable[f.index(x, y - 1)]);
    EXPECT_TRUE(f.usable[f.index(x + 3, y)]);
  }
}

TEST(DepthFrame, BoundaryPixelsAtADepthStepAreNotUsable) {
  const auto k = core::CameraIntrinsics::pinhole(80, 60, 75.0, 75.0, 39.5, 29.5);
  core::ImageF d = constantDepth(80, 60, 1.0f);
  for (int y = 0; y < 60; ++y)
    for (int x = 40; x < 80; ++x) d.at(x, y) = 2.0f;
  DepthFrameOptions o;  // boundaryRadius 2, boundaryJump 4 %
  const DepthFrame f = prepareDepthFrame(d, k, o);
  for (int y = 0; y < 60; ++y) {
    for (int x = 38; x <= 41; ++x) EXPECT_FALSE(f.usable[f.index(x, y)]) << x << "," << y;
    EXPECT_TRUE(f.usable[f.index(37, y)]);
    EXPECT_TRUE(f.usable[f.index(42, y)]);
  }
  // Normals next to the step (3 px away, within normalRadius) do not reach across it.
  EXPECT_NEAR(f.normals[f.index(37, 30)].z, -1.0f, 1e-4);
  EXPECT_NEAR(f.normals[f.index(42, 30)].z, -1.0f, 1e-4);
  // A step smaller than the relative jump is a surface, not a boundary.
  core::ImageF gentle = constantDepth(80, 60, 2.0f);
  for (int y = 0; y < 60; ++y)
    for (int x = 40; x < 80; ++x) gentle.at(x, y) = 2.05f;
  EXPECT_TRUE(prepareDepthFrame(gentle, k, o).usable[f.index(40, 30)]);
}

// A slanted plane seen through TUM fr1's distorted lens: points lie on the plane (the ray table
// undoes the distortion) and normals are right within a degree.
TEST(DepthFrame, PlaneNormalsAndUndistortedPoints) {
  const core::CameraIntrinsics k = *tumIntrinsicsForName("freiburg1");
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -0.8, -0.5));  // towards the camera
  const double dist = 1.2;                                         // n . X + dist = 0
  const core::ImageF depth = test::renderDepth(k, core::Pose::identity(), {{n, dist}});
  const DepthFrame f = prepareDepthFrame(depth, k);
  EXPECT_GT(f.usableCount, f.points.size() / 3);
  std::size_t checked = 0;
  double worstAngle = 0.0, worstOffset = 0.0;
  for (std::size_t i = 0; i < f.points.size(); ++i) {
    if (!f.usable[i]) continue;
    worstOffset = std::max(worstOffset, std::abs(glm::dot(n, glm::dvec3(f.points[i])) + dist));
    worstAngle = std::max(worstAngle, std::acos(std::min(1.0, glm::dot(n, glm::dvec3(f.normals[i])))) / kDeg);
    ++checked;
  }
  EXPECT_GT(checked, 50000u);
  EXPECT_LT(worstOffset, 2e-4 * 6.0);  // float points, depths up to 6 m
  EXPECT_LT(worstAngle, 1.0);
}

TEST(DepthFrame, PreparesAVgaFrameQuickly) {
  const core::CameraIntrinsics k = *tumIntrinsicsForName("freiburg1");
  const core::ImageF depth = test::renderDepth(k, test::cameraInWorld(0.6, 0, 10 * kDeg, 0),
                                               {{{0, 0, 1}, 0.0}, {{1, 0, 0}, -3.0}, {{0, 1, 0}, -1.0}}, 0.0015);
  (void)prepareDepthFrame(depth, k);  // builds the ray table once
  const int runs = std::getenv("RUNS") ? std::atoi(std::getenv("RUNS")) : 20;
  // The minimum over runs: the machine running the tests is often busy, and the minimum is what one
  // core free for the mapper gets.
  std::vector<double> ms, reuseMs;
  std::size_t usable = 0;
  DepthFrame reused;
  for (int i = 0; i < runs; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    usable += prepareDepthFrame(depth, k).usableCount;
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t0 = std::chrono::steady_clock::now();
    DepthFrameOptions serial;
    serial.parallel = false;
    prepareDepthFrame(depth, k, serial, reused);
    reuseMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    EXPECT_EQ(reused.usableCount, usable / (i + 1));
  }
  std::sort(ms.begin(), ms.end());
  std::sort(reuseMs.begin(), reuseMs.end());
  std::printf("[ timing ] prepareDepthFrame 640x480: min %.2f ms, median %.2f ms per frame; reusing the frame, "
              "one thread: min %.2f ms, median %.2f ms (%zu usable)\n",
              ms.front(), ms[ms.size() / 2], reuseMs.front(), reuseMs[reuseMs.size() / 2], usable / runs);
  EXPECT_GT(usable / runs, 200000u);
  // Loose bound (sanitizer and debug builds run here too); RelWithDebInfo measures ~3 ms.
  EXPECT_LT(ms.front(), 200.0);
}

}  // namespace
}  // namespace bsvr::mapping
