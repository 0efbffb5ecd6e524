#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "SyntheticDepth.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/FloorDetector.h"

namespace bsvr::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

core::CameraIntrinsics kinect() { return core::CameraIntrinsics::pinhole(640, 480, 525.0, 525.0, 319.5, 239.5); }

struct Case {
  double height, pitch, roll, yaw;
};

class FloorRecovery : public ::testing::TestWithParam<Case> {};

// Floor (z = 0) and a wall 3.5 m ahead, Kinect-like noise (sigma 1.5 mm * z^2, 6 mm at 2 m): the fit on
// ~500 floor samples is far better than a single point, so 5 mm / 0.3 deg hold with margin.
TEST_P(FloorRecovery, RecoversHeightPitchAndRoll) {
  const Case c = GetParam();
  const core::Pose cam = test::cameraInWorld(c.height, c.yaw, c.pitch * kDeg, c.roll * kDeg);
  const std::vector<test::WorldPlane> planes = {{{0, 0, 1}, 0.0},
                                                {glm::normalize(glm::dvec3(std::cos(c.yaw), std::sin(c.yaw), 0)), -3.5}};
  const core::ImageF depth = test::renderDepth(kinect(), cam, planes, 0.0015);
  const DepthFrame frame = prepareDepthFrame(depth, kinect());
  auto floor = detectFloor(frame);
  ASSERT_TRUE(floor.ok()) << floor.message();
  EXPECT_NEAR(floor->distance, c.height, 0.005);
  EXPECT_NEAR(floor->pitch / kDeg, c.pitch, 0.3);
  EXPECT_NEAR(floor->roll / kDeg, c.roll, 0.3);
  // The true up direction in the camera frame.
  const glm::dvec3 up = cam.inverse().rotate(glm::dvec3(0, 0, 1));
  EXPECT_LT(std::acos(std::min(1.0, glm::dot(up, floor->normal))) / kDeg, 0.3);
  EXPECT_GT(floor->inliers, 100);  // 158 when the camera looks up 4 deg
  EXPECT_EQ(floor->samples, 1000);
  EXPECT_LT(floor->rmsDistance, 0.01);

  // cameraToLevel is the camera's pose with its heading removed: z up, floor at z = 0.
  const core::Pose expected = core::Pose(glm::angleAxis(-c.yaw, glm::dvec3(0, 0, 1)), glm::dvec3(0)) *
                              core::Pose(cam.rotation(), glm::dvec3(0, 0, c.height));
  EXPECT_LT(core::Pose::rotationAngle(floor->cameraToLevel, expected) / kDeg, 0.3);
  EXPECT_NEAR(floor->cameraToLevel.translation().z, c.height, 0.005);
  // Floor points land on z = 0 (within noise), wall points above it.
  int floorPts = 0;
  for (std::size_t i = 0; i < frame.points.size(); i += 97) {
    if (!frame.usable[i]) continue;
    const glm::dvec3 world = cam.apply(glm::dvec3(frame.points[i]));
    const glm::dvec3 level = floor->cameraToLevel.apply(glm::dvec3(frame.points[i]));
    EXPECT_NEAR(level.z, world.z, 0.02 + 0.01 * glm::length(world - cam.translation()));
    floorPts += world.z < 0.05 ? 1 : 0;
  }
  EXPECT_GT(floorPts, 100);
}

INSTANTIATE_TEST_SUITE_P(Poses, FloorRecovery,
                         ::testing::Values(Case{0.55, 8.0, 3.0, 0.0}, Case{0.80, -4.0, -6.0, 1.1},
                                           Case{0.35, 12.0, 0.0, -2.5}));

TEST(FloorDetector, DeterministicForASeed) {
  const core::Pose cam = test::cameraInWorld(0.5, 0.0, 6 * kDeg, 2 * kDeg);
  const core::ImageF depth = test::renderDepth(kinect(), cam, {{{0, 0, 1}, 0.0}, {{1, 0, 0}, -3.0}}, 0.0015);
  const DepthFrame frame = prepareDepthFrame(depth, kinect());
  auto a = detectFloor(frame), b = detectFloor(frame);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->normal, b->normal);
  EXPECT_EQ(a->distance, b->distance);
  EXPECT_EQ(a->inliers, b->inliers);
}

TEST(FloorDetector, WallOnlyFrameHasNoFloor) {
  // Level camera 1 m from a wall: the floor is below the field of view.
  const core::Pose cam = test::cameraInWorld(0.55, 0.0, 0.0, 0.0);
  const core::ImageF depth = test::renderDepth(kinect(), cam, {{{0, 0, 1}, 0.0}, {{1, 0, 0}, -1.0}});
  const DepthFrame frame = prepareDepthFrame(depth, kinect());
  ASSERT_GT(frame.usableCount, 100000u);
  auto floor = detectFloor(frame);
  ASSERT_FALSE(floor.ok());
  EXPECT_NE(floor.message().find("no plane within 15 deg"), std::string::npos) << floor.message();
}

TEST(FloorDetector, CeilingIsNotAFloor) {
  // Camera pitched up under a ceiling at 2.4 m, no floor in view: the ceiling is horizontal but the
  // camera is below it, so its normal towards the camera points down.
  const core::Pose cam = test::cameraInWorld(1.4, 0.0, -60 * kDeg, 0.0);
  const core::ImageF depth = test::renderDepth(kinect(), cam, {{{0, 0, -1}, 2.4}});
  const DepthFrame frame = prepareDepthFrame(depth, kinect());
  ASSERT_GT(frame.usableCount, 100000u);
  FloorDetectorOptions o;
  o.expectedUp = cam.inverse().rotate(glm::dvec3(0, 0, 1));
  auto floor = detectFloor(frame, o);
  EXPECT_FALSE(floor.ok());
}

TEST(FloorDetector, EmptyFrameFailsWithMessage) {
  const DepthFrame frame = prepareDepthFrame(core::ImageF(640, 480, 1, 0.0f), kinect());
  auto floor = detectFloor(frame);
  ASSERT_FALSE(floor.ok());
  EXPECT_NE(floor.message().find("too few usable depth points (0"), std::string::npos) << floor.message();
}

TEST(FloorDetector, SmallFloorPatchBelowInlierShareFails) {
  // Floor in the bottom fifth of the image (wall 2 m ahead): found with the default share, not with
  // minInlierShare 0.5.
  const core::Pose cam = test::cameraInWorld(0.55, 0.0, 0.0, 0.0);
  const core::ImageF depth = test::renderDepth(kinect(), cam, {{{0, 0, 1}, 0.0}, {{1, 0, 0}, -2.0}});
  const DepthFrame frame = prepareDepthFrame(depth, kinect());
  auto found = detectFloor(frame);
  ASSERT_TRUE(found.ok()) << found.message();
  EXPECT_NEAR(found->distance, 0.55, 0.005);
  EXPECT_LT(found->inliers, 500);
  FloorDetectorOptions o;
  o.minInlierShare = 0.5;
  auto floor = detectFloor(frame, o);
  ASSERT_FALSE(floor.ok());
  EXPECT_NE(floor.message().find("samples within"), std::string::npos) << floor.message();
}

}  // namespace
}  // namespace bsvr::mapping
