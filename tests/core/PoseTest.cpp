#include <gtest/gtest.h>

#include <glm/gtc/constants.hpp>

#include <random>

#include "bsvr/core/Pose.h"

using bsvr::core::Pose;

namespace {
Pose randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  glm::dquat q(u(rng), u(rng), u(rng), u(rng));
  return {q, glm::dvec3(5 * u(rng), 5 * u(rng), 5 * u(rng))};
}
void expectNear(const glm::dvec3& a, const glm::dvec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}
}  // namespace

TEST(Pose, ComposeAppliesRightThenLeft) {
  std::mt19937 rng(1);
  for (int i = 0; i < 100; ++i) {
    const Pose a = randomPose(rng), b = randomPose(rng);
    const glm::dvec3 p(0.3, -1.2, 2.5);
    expectNear((a * b).apply(p), a.apply(b.apply(p)), 1e-12);
  }
}

TEST(Pose, InverseUndoes) {
  std::mt19937 rng(2);
  for (int i = 0; i < 100; ++i) {
    const Pose a = randomPose(rng);
    const Pose e = a * a.inverse();
    EXPECT_LT(glm::length(e.translation()), 1e-12);
    EXPECT_LT(Pose::rotationAngle(e, Pose::identity()), 1e-7);
  }
}

TEST(Pose, MatrixRoundTrip) {
  std::mt19937 rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose a = randomPose(rng);
    const Pose b = Pose::fromMatrix(a.toMatrix());
    EXPECT_LT(Pose::translationDistance(a, b), 1e-12);
    EXPECT_LT(Pose::rotationAngle(a, b), 1e-7);
    const glm::dvec3 p(1, 2, 3);
    const glm::dvec4 m = a.toMatrix() * glm::dvec4(p, 1.0);
    expectNear(glm::dvec3(m), a.apply(p), 1e-12);
  }
}

TEST(Pose, YawAndPlanarPose) {
  const Pose p = Pose::fromXYYaw(1.0, 2.0, 0.5);
  EXPECT_NEAR(p.yaw(), 0.5, 1e-12);
  expectNear(p.apply({1, 0, 0}), {1.0 + std::cos(0.5), 2.0 + std::sin(0.5), 0.0}, 1e-12);
}

TEST(Pose, InterpolateEndpointsAndMidpoint) {
  const Pose a = Pose::fromXYYaw(0, 0, 0.0);
  const Pose b = Pose::fromXYYaw(2, 4, glm::half_pi<double>());
  EXPECT_LT(Pose::translationDistance(Pose::interpolate(a, b, 0.0), a), 1e-12);
  EXPECT_LT(Pose::rotationAngle(Pose::interpolate(a, b, 1.0), b), 1e-7);
  const Pose m = Pose::interpolate(a, b, 0.5);
  expectNear(m.translation(), {1, 2, 0}, 1e-12);
  EXPECT_NEAR(m.yaw(), glm::quarter_pi<double>(), 1e-9);
}

TEST(Pose, InterpolateTakesShortestArc) {
  const Pose a = Pose::fromXYYaw(0, 0, glm::radians(170.0));
  const Pose b = Pose::fromXYYaw(0, 0, glm::radians(-170.0));
  const Pose m = Pose::interpolate(a, b, 0.5);
  EXPECT_NEAR(std::abs(m.yaw()), glm::pi<double>(), 1e-9);
}

TEST(Pose, EulerZYXMatchesComposition) {
  const Pose p = Pose::fromEulerZYX(0.3, -0.2, 0.1, {1, 2, 3});
  const Pose q = Pose::fromXYYaw(0, 0, 0.3) * Pose({glm::angleAxis(-0.2, glm::dvec3(0, 1, 0))}, {}) *
                 Pose({glm::angleAxis(0.1, glm::dvec3(1, 0, 0))}, {});
  EXPECT_LT(Pose::rotationAngle(p, q), 1e-9);
}
