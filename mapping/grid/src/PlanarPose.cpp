#include "bsvr/mapping/grid/PlanarPose.h"

#include <cmath>
#include <numbers>

namespace bsvr::mapping {

PlanarPose PlanarPose::fromPose(const core::Pose& p) {
  return {p.translation().x, p.translation().y, p.yaw()};
}

PlanarCovariance diagonalCovariance(double sigmaX, double sigmaY, double sigmaYaw) {
  PlanarCovariance c{};
  c[0] = sigmaX * sigmaX;
  c[4] = sigmaY * sigmaY;
  c[8] = sigmaYaw * sigmaYaw;
  return c;
}

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

}  // namespace bsvr::mapping
