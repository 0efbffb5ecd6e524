// Superimposition on frames ray-cast in an analytic room (exact truth): hand-held 6-DOF tracking
// without a prior, and robot-mode 3-DOF correction of a biased odometry prior against the grid.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "SyntheticRoom.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/mapper/Superimposer.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/Features.h"
#include "bsvr/mapping/rgbd/FloorDetector.h"

using namespace bsvr;

namespace {
// A walk through the room: 1.6 m forward, turning 24 degrees, bobbing 3 cm, pitched down 12 degrees.
core::Pose handheldTruth(int i) {
  const double s = i / 40.0;
  const double yaw = glm::radians(-12.0 + 24.0 * s);
  const double pitch = glm::radians(-12.0);
  const glm::dvec3 eye(4.6 - 1.6 * s, 2.0 + 0.4 * s, 1.3 + 0.03 * std::sin(6.0 * s));
  // Looking towards -x (the pillar and the west wall).
  const glm::dvec3 fwd(-std::cos(yaw) * std::cos(pitch), std::sin(yaw) * std::cos(pitch), std::sin(pitch));
  return test::SyntheticRoom::lookAlong(eye, fwd);
}
}  // namespace

TEST(Superimposer, HandheldTracksSixDegreesOfFreedomWithoutAPrior) {
  test::SyntheticRoom room;
  mapping::SuperimposeOptions o;
  o.mode = mapping::SuperimposeMode::Handheld;
  mapping::Superimposer sup(o, nullptr);
  double sumSq = 0, maxErr = 0, maxAngle = 0;
  int n = 0;
  for (int i = 0; i <= 40; ++i) {
    const core::Pose truth = handheldTruth(i);
    core::ImageU8 rgb;
    core::ImageF depth;
    room.render(truth, 100 + i, rgb, depth);
    const mapping::DepthFrame frame = mapping::prepareDepthFrame(depth, room.intrinsics);
    const auto features = mapping::extractFeatures(rgb, frame);
    // The first frame anchors the map at its true pose, so errors are in the room's frame.
    auto r = sup.add(i, frame, features, i == 0 ? std::optional<core::Pose>(truth) : std::nullopt, std::nullopt);
    ASSERT_TRUE(r) << r.message();
    if (i > 0) EXPECT_NE(r->guessSource, "odometry");
    const double e = core::Pose::translationDistance(r->worldFromCamera, truth);
    sumSq += e * e;
    ++n;
    maxErr = std::max(maxErr, e);
    maxAngle = std::max(maxAngle, glm::degrees(core::Pose::rotationAngle(r->worldFromCamera, truth)));
  }
  const double rms = std::sqrt(sumSq / n);
  std::printf("[ measured ] hand-held: RMS %.4f m, max %.4f m, max %.3f deg over %d frames\n", rms, maxErr, maxAngle, n);
  // Depth noise 1.5 mm at 1 m over thousands of point-to-plane pairs per frame: each keyframe hop
  // adds well under a millimetre; ten hops stay far below the 1 cm.
  EXPECT_LT(rms, 0.01);
  EXPECT_LT(maxAngle, 0.5);
}

TEST(Superimposer, RobotModeCorrectsABiasedOdometryPriorAgainstTheGrid) {
  test::SyntheticRoom room;
  auto field = mapping::LikelihoodField::create(room.grid());
  ASSERT_TRUE(field) << field.message();
  mapping::SuperimposeOptions o;
  o.mode = mapping::SuperimposeMode::Robot;
  o.priorWeight = 0.0;  // a drifting wheel odometry is a guess only, not a pose to be pulled to
  mapping::Superimposer sup(o, std::make_shared<const mapping::LikelihoodField>(std::move(*field)));
  // Camera 0.1 m ahead of the base, 1.0 m up, pitched 10 degrees down.
  const core::Pose mount = test::SyntheticRoom::lookAlong(
      {0.1, 0.0, 1.0}, {std::cos(glm::radians(10.0)), 0.0, -std::sin(glm::radians(10.0))});
  mapping::FloorDetectorOptions fo;
  fo.expectedUp = mount.inverse().rotate({0.0, 0.0, 1.0});
  double sumSq = 0, maxAngle = 0;
  int n = 0, floors = 0;
  for (int i = 0; i <= 30; ++i) {
    const core::Pose base = core::Pose::fromXYYaw(4.8 - 0.05 * i, 2.2 + 0.01 * i, glm::radians(180.0 - 0.8 * i));
    const core::Pose truth = base * mount;
    // Odometry off by a growing bias: 2 % of the distance and 0.5 degree per metre, plus 1 cm.
    const double travelled = 0.051 * i;
    const core::Pose odo = core::Pose::fromXYYaw(0.01 + 0.02 * travelled, -0.01, glm::radians(0.5 * travelled)) * base;
    core::ImageU8 rgb;
    core::ImageF depth;
    room.render(truth, 500 + i, rgb, depth);
    const mapping::DepthFrame frame = mapping::prepareDepthFrame(depth, room.intrinsics);
    auto floor = mapping::detectFloor(frame, fo);
    if (floor) ++floors;
    auto r = sup.add(i, frame, mapping::extractFeatures(rgb, frame), odo * mount,
                     floor ? std::optional<mapping::FloorPlane>(*floor) : std::nullopt);
    ASSERT_TRUE(r) << r.message();
    EXPECT_EQ(r->guessSource, i == 0 ? "first frame" : "odometry");
    if (i > 0) EXPECT_GT(r->mapPairs, 50) << "frame " << i;
    if (i == 0) continue;  // the first frame is placed at its prior, by definition
    const double e = core::Pose::translationDistance(r->worldFromCamera, truth);
    sumSq += e * e;
    ++n;
    maxAngle = std::max(maxAngle, glm::degrees(core::Pose::rotationAngle(r->worldFromCamera, truth)));
  }
  const double rms = std::sqrt(sumSq / n);
  std::printf("[ measured ] robot mode: RMS %.4f m, max %.3f deg; floor found in %d of 31 frames\n", rms, maxAngle, floors);
  EXPECT_EQ(floors, 31);
  // The prior is off by 1-4 cm and up to 0.8 degrees; the grid (5 cm cells) and the first frame's
  // 1.4 cm offset (kept by frame-to-frame terms) bound what the solve can recover.
  EXPECT_LT(rms, 0.02);
  EXPECT_LT(maxAngle, 0.5);
}

TEST(Superimposer, RobotModeRestartsFromTheLocalisedPoseWhenNothingOverlapsTheKeyframes) {
  test::SyntheticRoom room;
  auto field = mapping::LikelihoodField::create(room.grid());
  ASSERT_TRUE(field) << field.message();
  mapping::Superimposer sup({}, std::make_shared<const mapping::LikelihoodField>(std::move(*field)));
  const core::Pose mount = test::SyntheticRoom::lookAlong(
      {0.1, 0.0, 1.0}, {std::cos(glm::radians(10.0)), 0.0, -std::sin(glm::radians(10.0))});
  auto frameAt = [&](const core::Pose& base, int seed) {
    core::ImageU8 rgb;
    core::ImageF depth;
    room.render(base * mount, seed, rgb, depth);
    mapping::DepthFrame f = mapping::prepareDepthFrame(depth, room.intrinsics);
    auto features = mapping::extractFeatures(rgb, f);
    return std::make_pair(std::move(f), std::move(features));
  };
  // Three frames looking west, then the robot is carried to the other end, facing the east wall
  // from 0.45 m: only that wall in view (no floor), which no keyframe has seen.
  std::size_t i = 0;
  for (; i < 3; ++i) {
    const core::Pose base = core::Pose::fromXYYaw(4.8 - 0.05 * i, 2.0, glm::pi<double>());
    auto [f, feats] = frameAt(base, 40 + static_cast<int>(i));
    ASSERT_TRUE(sup.add(i, f, feats, base * mount, std::nullopt));
  }
  const core::Pose far = core::Pose::fromXYYaw(5.45, 3.0, 0.0);
  auto [f, feats] = frameAt(far, 50);
  auto r = sup.add(i++, f, feats, far * mount, std::nullopt);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->guessSource, "odometry (no overlap with the keyframes)");
  EXPECT_TRUE(r->keyframe);
  EXPECT_LT(core::Pose::translationDistance(r->worldFromCamera, far * mount), 1e-9);
  // The next frame there is superimposed normally against the new keyframe.
  const core::Pose next = core::Pose::fromXYYaw(5.43, 3.0, 0.0);
  auto [f2, feats2] = frameAt(next, 51);
  auto r2 = sup.add(i, f2, feats2, next * mount, std::nullopt);
  ASSERT_TRUE(r2) << r2.message();
  EXPECT_EQ(r2->guessSource, "odometry");
  EXPECT_GT(r2->pointPairs, 500);
}

// A camera on a tilt unit nodding up to look at the upper walls (robot mode): the frames looking up
// show no floor, so their pitch comes from the unit's reading, here biased by 0.4 degrees (backlash
// of the unit, a mount off its calibration). With the tilt solved as a fourth unknown the walls and
// the features hold each frame to its true tilt; without it the bias stays in the poses.
TEST(Superimposer, RobotModeSolvesTheTiltOfACameraLookingUp) {
  test::SyntheticRoom room;
  auto field = mapping::LikelihoodField::create(room.grid());
  ASSERT_TRUE(field) << field.message();
  auto grid = std::make_shared<const mapping::LikelihoodField>(std::move(*field));
  // Camera 0.1 m ahead of the base, 0.55 m up, pitched 10 degrees down at tilt 0.
  const core::Pose mount = test::SyntheticRoom::lookAlong(
      {0.1, 0.0, 0.55}, {std::cos(glm::radians(10.0)), 0.0, -std::sin(glm::radians(10.0))});
  mapping::FloorDetectorOptions fo;
  const double bias = glm::radians(0.4);
  struct Run {
    double maxTiltError = 0.0, maxUpTiltError = 0.0, rms = 0.0;  // degrees, degrees, metres
    int upFrames = 0;
  };
  auto run = [&](bool solveTilt) {
    mapping::Superimposer sup({}, grid);
    Run out;
    double sumSq = 0;
    int n = 0;
    for (int i = 0; i <= 30; ++i) {
      // Driving west at 0.3 m/s (30 frames/s thinned to 10), nodding 0 -> 36 -> 0 degrees.
      const double tilt = glm::radians(36.0) * (1.0 - std::abs(i - 15) / 15.0);
      const core::Pose base = core::Pose::fromXYYaw(5.0 - 0.03 * i, 2.0 + 0.005 * i, glm::pi<double>());
      const core::Pose truth = base * core::tiltedMount(mount, tilt);
      core::ImageU8 rgb;
      core::ImageF depth;
      room.render(truth, 700 + i, rgb, depth);
      const mapping::DepthFrame frame = mapping::prepareDepthFrame(depth, room.intrinsics);
      fo.expectedUp = core::tiltedMount(mount, tilt).inverse().rotate({0.0, 0.0, 1.0});
      auto floor = mapping::detectFloor(frame, fo);
      // The reading is exact at rest (tilt 0), biased once the unit has moved.
      const double reading = i == 0 ? tilt : tilt + bias;
      auto r = sup.add(i, frame, mapping::extractFeatures(rgb, frame), base * core::tiltedMount(mount, reading),
                       floor ? std::optional<mapping::FloorPlane>(*floor) : std::nullopt, solveTilt);
      EXPECT_TRUE(r) << r.message();
      if (!r) continue;
      if (!floor) ++out.upFrames;
      // The tilt error: the angle between the solved and true optical axes' elevations.
      const glm::dvec3 zs = r->worldFromCamera.rotate({0.0, 0.0, 1.0}), zt = truth.rotate({0.0, 0.0, 1.0});
      const double e = std::abs(glm::degrees(std::asin(std::clamp(zs.z, -1.0, 1.0)) - std::asin(std::clamp(zt.z, -1.0, 1.0))));
      out.maxTiltError = std::max(out.maxTiltError, e);
      if (!floor) out.maxUpTiltError = std::max(out.maxUpTiltError, e);
      const double d = core::Pose::translationDistance(r->worldFromCamera, truth);
      sumSq += d * d;
      ++n;
    }
    out.rms = n ? std::sqrt(sumSq / n) : 1.0;
    return out;
  };
  const Run solved = run(true), fixed = run(false);
  std::printf("[ measured ] tilt reading biased 0.4 deg: max tilt error solved %.3f deg (%.3f without a floor, RMS %.4f m), "
              "fixed %.3f deg (%.3f without a floor, RMS %.4f m); %d frames without a floor\n",
              solved.maxTiltError, solved.maxUpTiltError, solved.rms, fixed.maxTiltError, fixed.maxUpTiltError, fixed.rms,
              solved.upFrames);
  // The nod's upper half shows no floor (it is what the tilt solve is for).
  EXPECT_GE(solved.upFrames, 8);
  // Without the solve the reading's bias is the error where no floor is seen.
  EXPECT_GT(fixed.maxUpTiltError, 0.35);
  // Solved: the walls' point-to-plane pairs span 2 m of height (0.15 degree is 5 mm at 2 m); where the
  // floor is seen far off at a steep tilt the floor's own pitch is good to ~0.2 degree (the robot-mode
  // test above), and solving the tilt there too does better.
  EXPECT_LT(solved.maxUpTiltError, 0.15);
  EXPECT_LT(solved.maxTiltError, 0.2);
  EXPECT_LT(solved.maxTiltError, fixed.maxTiltError);
  EXPECT_LT(solved.rms, 0.01);
}
