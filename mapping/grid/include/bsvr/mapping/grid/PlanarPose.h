// mapping/grid: the planar (x, y, yaw) pose the particle filter and the scan matcher work in, and its
// 3x3 covariance. Conversions to and from core::Pose drop z, roll and pitch (the robot drives on a
// floor); core::Pose stays the type at the module's edges.
#pragma once
#include <array>

#include "bsvr/core/Pose.h"

namespace bsvr::mapping {

struct PlanarPose {
  double x = 0.0, y = 0.0, yaw = 0.0;  // metres, metres, radians

  static PlanarPose fromPose(const core::Pose& p);
  core::Pose toPose() const { return core::Pose::fromXYYaw(x, y, yaw); }
};

// Row-major covariance over (x, y, yaw): m^2, m^2, rad^2 on the diagonal.
using PlanarCovariance = std::array<double, 9>;
PlanarCovariance diagonalCovariance(double sigmaX, double sigmaY, double sigmaYaw);

// Wraps an angle to (-pi, pi].
double wrapAngle(double a);

}  // namespace bsvr::mapping
