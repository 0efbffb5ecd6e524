// Analytic ground motions for the physics tests: a(t) = A sin(2 pi f (t - t0)) for t >= t0 (zero
// before), starting from rest, with velocity and displacement integrated in closed form.
#pragma once
#include <cmath>
#include <numbers>

#include "bsvr/physics/World.h"

namespace bsvr::physics::test {

struct SineMotion {
  double amplitude = 0.0;  // m/s^2
  double frequency = 1.0;  // Hz
  double start = 0.0;      // s
  double duration = 1e9;   // s of shaking; afterwards the ground keeps its last velocity (a = 0)
  glm::dvec3 direction{1.0, 0.0, 0.0};

  double acceleration(double t) const {
    const double tau = t - start;
    if (tau <= 0.0 || tau > duration) return 0.0;
    return amplitude * std::sin(omega() * tau);
  }
  double omega() const { return 2.0 * std::numbers::pi * frequency; }
  // v(tau) = A/w (1 - cos w tau), d(tau) = A/w tau - A/w^2 sin w tau.
  double velocityScalar(double t) const {
    const double tau = std::min(t - start, duration);
    if (tau <= 0.0) return 0.0;
    return amplitude / omega() * (1.0 - std::cos(omega() * tau));
  }
  double displacementScalar(double t) const {
    const double tau = t - start;
    if (tau <= 0.0) return 0.0;
    const double w = omega();
    if (tau <= duration) return amplitude / w * tau - amplitude / (w * w) * std::sin(w * tau);
    const double dEnd = amplitude / w * duration - amplitude / (w * w) * std::sin(w * duration);
    return dEnd + velocityScalar(t) * (tau - duration);
  }
  GroundState operator()(double t) const {
    return {direction * displacementScalar(t), direction * velocityScalar(t)};
  }
};

}  // namespace bsvr::physics::test
