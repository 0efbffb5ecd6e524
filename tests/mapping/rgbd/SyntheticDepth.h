// Test helper: exact depth images of planes seen by a pinhole (optionally distorted) camera, and the
// camera poses of a level-mounted camera with a given height, pitch and roll.
#pragma once
#include <glm/geometric.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"
#include "bsvr/core/Pose.h"

namespace bsvr::test {

struct WorldPlane {
  glm::dvec3 normal;  // n . X + offset = 0 (world frame)
  double offset;
};

// Optical frame -> world (z up, floor at z = 0) for a camera at `height` with yaw, pitch (> 0 looks
// down) and roll, as Pose::fromEulerZYX of the camera body.
inline core::Pose cameraInWorld(double height, double yaw, double pitch, double roll, glm::dvec3 xy = {0, 0, 0}) {
  const core::Pose body = core::Pose::fromEulerZYX(yaw, pitch, roll, glm::dvec3(xy.x, xy.y, height));
  // body * (optical in body): optical axes expressed in the body frame.
  const glm::dmat3 opticalInBody(glm::dvec3(0, -1, 0), glm::dvec3(0, 0, -1), glm::dvec3(1, 0, 0));
  return body * core::Pose(glm::quat_cast(opticalInBody), glm::dvec3(0));
}

// Depth along the optical axis of the nearest plane for every pixel; 0 where no plane is hit ahead.
// sigmaPerM2 > 0 adds Kinect-like noise (sigma = sigmaPerM2 * z^2) from `seed`.
inline core::ImageF renderDepth(const core::CameraIntrinsics& k, const core::Pose& cameraToWorld,
                                const std::vector<WorldPlane>& planes, double sigmaPerM2 = 0.0,
                                unsigned seed = 7) {
  core::ImageF depth(k.width, k.height, 1, 0.0f);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const glm::dvec3 c = cameraToWorld.translation();
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const glm::dvec3 ray = k.unproject({x, y}, 1.0);  // z = 1: t below is the depth
      const glm::dvec3 d = cameraToWorld.rotate(ray);
      double best = std::numeric_limits<double>::infinity();
      for (const WorldPlane& p : planes) {
        const double den = glm::dot(p.normal, d);
        if (std::abs(den) < 1e-12) continue;
        const double t = -(glm::dot(p.normal, c) + p.offset) / den;
        if (t > 1e-6 && t < best) best = t;
      }
      if (std::isfinite(best)) {
        if (sigmaPerM2 > 0) best += sigmaPerM2 * best * best * noise(rng);
        depth.at(x, y) = static_cast<float>(best);
      }
    }
  return depth;
}

}  // namespace bsvr::test
