// Differential-drive kinematics, limits, wall contact, odometry drift and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "SimTestSupport.h"
#include "TestSupport.h"

namespace bsvr::sim {
namespace {
using namespace testing;

double dist(const core::Pose& a, const core::Pose& b) { return core::Pose::translationDistance(a, b); }

TEST(Kinematics, OneMetreStraightMovesOneMetreAndOdometryDriftsAsConfigured) {
  SimOptions o;
  o.noise = false;  // systematic errors only: exactly predictable
  auto robot = makeRobot(o, 2.0, 2.5, 0.0);
  const core::Pose start = *robot->truePose();
  for (int i = 0; i < 10; ++i) robot->drive(0.3, 0.0, 1.0 / 3.0);
  EXPECT_NEAR(robot->time(), 10.0 / 3.0, 1e-12);
  EXPECT_NEAR(dist(start, *robot->truePose()), 1.0, 1e-9);
  EXPECT_NEAR(robot->truePose()->yaw(), 0.0, 1e-12);
  EXPECT_FALSE(robot->bumped());
  // Odometry: 2 % long, 1 degree of yaw per metre, starting at the identity.
  const core::Pose odo = robot->odometry();
  EXPECT_NEAR(odo.yaw(), o.odometry.yawDriftPerMetre * 1.0, 1e-9);
  EXPECT_NEAR(glm::length(odo.translation()), 1.02, 1e-4);  // chord of the slightly curved path
  EXPECT_GT(odo.translation().y, 0.0);  // drifting to the left

  SimOptions noisy;
  noisy.seed = 5;
  auto r2 = makeRobot(noisy, 2.0, 2.5, 0.0);
  for (int i = 0; i < 10; ++i) r2->drive(0.3, 0.0, 1.0 / 3.0);
  EXPECT_NEAR(dist(start, *r2->truePose()), 1.0, 1e-9);
  // Random parts: sigma 1 cm/sqrt(m) in distance, 5 mrad/sqrt(m) in yaw; 4 sigma bounds.
  EXPECT_NEAR(glm::length(r2->odometry().translation()), 1.02, 0.04);
  EXPECT_NEAR(r2->odometry().yaw(), noisy.odometry.yawDriftPerMetre, 0.02);
  EXPECT_GT(core::Pose::translationDistance(r2->odometry(), odo), 1e-6);  // the noise is there
}

TEST(Kinematics, CommandsAreClampedToTheLimits) {
  SimOptions o;
  o.noise = false;
  auto robot = makeRobot(o, 3.0, 2.5, 0.0);
  robot->drive(5.0, 10.0, 1.0);  // clamped to 0.3 m/s, 1 rad/s: an arc of radius 0.3 m through 1 rad
  EXPECT_NEAR(robot->truePose()->yaw(), 1.0, 1e-12);
  EXPECT_NEAR(dist(core::Pose::fromXYYaw(3.0, 2.5, 0), *robot->truePose()), 2 * 0.3 * std::sin(0.5), 1e-9);
  robot->drive(-5.0, -10.0, 1.0);  // and back along the same arc
  EXPECT_NEAR(robot->truePose()->translation().x, 3.0, 1e-9);
  EXPECT_NEAR(robot->truePose()->translation().y, 2.5, 1e-9);
  EXPECT_NEAR(robot->truePose()->yaw(), 0.0, 1e-12);
  // Nonsense commands do nothing.
  robot->drive(std::nan(""), 0.0, 1.0);
  robot->drive(0.3, 0.0, -1.0);
  EXPECT_NEAR(robot->truePose()->translation().x, 3.0, 1e-9);
}

TEST(Kinematics, DrivingIntoAWallStopsBeforeTouchingIt) {
  SimOptions o;
  o.noise = false;
  auto robot = makeRobot(o, 7.0, 2.5, 0.0);  // 0.95 m from the x = 7.95 face
  for (int i = 0; i < 10; ++i) robot->drive(0.3, 0.0, 1.0);
  EXPECT_TRUE(robot->bumped());
  const double x = robot->truePose()->translation().x;
  EXPECT_LE(x, kMeetingXMax - o.robotRadius);
  EXPECT_GT(x, kMeetingXMax - o.robotRadius - 0.3 * o.subStep - 1e-9);
  // Odometry saw the travel that happened (stalled wheels), not the command.
  EXPECT_NEAR(robot->odometry().translation().x, 1.02 * (x - 7.0), 0.01);
  // Turning in place and backing away are allowed.
  robot->drive(0.0, 1.0, 0.5);
  EXPECT_FALSE(robot->bumped());
  robot->drive(-0.3, 0.0, 1.0);
  EXPECT_FALSE(robot->bumped());
  EXPECT_LT(robot->truePose()->translation().x, x - 0.2);

  // Diagonally into a corner: never closer than the radius to any wall.
  auto r2 = makeRobot(o, 1.0, 1.0, -2.3);
  for (int i = 0; i < 100; ++i) {
    r2->drive(0.3, 0.05, 0.1);
    const auto p = r2->truePose()->translation();
    ASSERT_GE(p.x - kMeetingXMin, o.robotRadius - 1e-9);
    ASSERT_GE(p.y - kMeetingYMin, o.robotRadius - 1e-9);
  }
  EXPECT_TRUE(r2->bumped());
}

TEST(Kinematics, SameSeedSameRunDifferentSeedDifferentRun) {
  auto run = [](std::uint64_t seed) {
    SimOptions o;
    o.seed = seed;
    auto robot = makeRobot(o, 2.0, 2.5, 0.3);
    std::vector<float> ranges;
    for (int i = 0; i < 20; ++i) {
      robot->drive(0.25, 0.2 * std::sin(i), 0.2);
      for (const auto& s : robot->scan()) ranges.insert(ranges.end(), s.ranges.begin(), s.ranges.end());
    }
    return std::make_pair(robot->odometry().toMatrix(), ranges);
  };
  const auto a = run(11), b = run(11), c = run(12);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second.size(), b.second.size());
  EXPECT_TRUE(std::equal(a.second.begin(), a.second.end(), b.second.begin(),
                         [](float x, float y) { return (std::isnan(x) && std::isnan(y)) || x == y; }));
  EXPECT_NE(a.first, c.first);
}

TEST(SimulatedRobot, BadInputFailsWithAClearMessage) {
  SimOptions o;
  o.start = StartPose{7.97, 2.5, 0.0};  // in the wall
  auto r = SimulatedRobot::create(o, officeDir());
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("start pose"), std::string::npos) << r.message();
  o.start = StartPose{-3.0, 2.5, 0.0};  // outside
  r = SimulatedRobot::create(o, officeDir());
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("outside the building"), std::string::npos) << r.message();
  o.start.reset();
  auto missing = SimulatedRobot::create(o, test::scratchDir());
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("truth.glb"), std::string::npos) << missing.message();
  SimOptions bad;
  bad.panoramaWidth = 1001;
  auto b = SimulatedRobot::create(bad, officeDir());
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("panoramaWidth"), std::string::npos) << b.message();
}

TEST(SimulatedRobot, DefaultStartIsAFreeSpotAndCalibrationDescribesTheSensors) {
  auto r = SimulatedRobot::create(SimOptions{}, officeDir());
  ASSERT_TRUE(r) << r.message();
  const auto p = (*r)->truePose()->translation();
  EXPECT_FALSE((*r)->laserGeometry().intersectsCircle(glm::dvec2(p), 0.5));
  const auto& cal = (*r)->calibration();
  EXPECT_EQ(cal.lasers.size(), 2u);
  EXPECT_TRUE(cal.lasers[0].ranges.empty());
  EXPECT_EQ(cal.rgbd.width, 640);
  EXPECT_DOUBLE_EQ(cal.rgbd.fx, 525.0);
  // Camera_pos (0.10, 0, 0.55), optical axis forward and 10 degrees down.
  EXPECT_NEAR(cal.rgbdMount.translation().z, 0.55, 1e-12);
  const glm::dvec3 axis = cal.rgbdMount.rotate({0, 0, 1});
  EXPECT_NEAR(axis.x, std::cos(10 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(axis.z, -std::sin(10 * std::numbers::pi / 180), 1e-9);
  EXPECT_NEAR(cal.rgbdMount.rotate({1, 0, 0}).y, -1.0, 1e-9);  // image right = robot right
  EXPECT_NEAR(cal.panoramaMount.translation().z, 1.2, 1e-12);
}

}  // namespace
}  // namespace bsvr::sim
