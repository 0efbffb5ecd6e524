// Test-only laser and odometry simulation for the grid-mapping tests: ray-casts a fine TRUE
// occupancy grid with core::castRay, adds Gaussian range noise (1 cm + 0.5 % of range), and models
// the ARC's two 270-degree lasers (0.25-degree steps, 30 m): the front one at +0.15 m x, the rear one
// at -0.15 m x turned by 180 degrees. Also a small unicycle path follower producing true poses, and a
// drifting odometry. engine/sim's real sensor simulator is not used here on purpose (mapping tests
// must not depend on it).
#pragma once
#include <glm/vec2.hpp>

#include <random>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::test {

struct WallRect {
  glm::dvec2 min, max;  // axis-aligned solid rectangle, metres
};

// A grid of `resolution` covering [lo, hi]: Occupied where a rectangle overlaps the cell, Free
// elsewhere inside `interior` (everywhere when not given), Unknown outside it.
core::OccupancyGrid rasterise(const std::vector<WallRect>& walls, glm::dvec2 lo, glm::dvec2 hi, double resolution,
                              const WallRect* interior = nullptr);

struct LaserSimOptions {
  double noiseConst = 0.01;   // metres
  double noiseRel = 0.005;    // share of the range
  double rangeMax = 30.0;
  double fovDeg = 270.0;
  double incrementDeg = 0.25;
};

class ScanSimulator {
 public:
  ScanSimulator(const core::OccupancyGrid& truth, const LaserSimOptions& options, unsigned long long seed);
  // Front and rear scan with the base at `truePose` (map frame).
  std::vector<core::LaserScan> scan(const core::Pose& truePose, double timestamp);
  // Noise-free beams (sensor origin and true endpoint, map frame) of the last scan()'s returns.
  struct Beam {
    glm::dvec2 origin, end;
  };
  const std::vector<Beam>& lastTrueBeams() const { return m_trueBeams; }

 private:
  core::LaserScan scanOne(const core::Pose& truePose, const core::Pose& mount, const char* name, double timestamp);

  const core::OccupancyGrid& m_truth;
  LaserSimOptions m_options;
  std::mt19937_64 m_rng;
  std::vector<Beam> m_trueBeams;
};

// True poses every dt seconds along waypoints, driven by a unicycle follower (<= vMax, <= wMax).
std::vector<core::Pose> followWaypoints(const core::Pose& start, const std::vector<glm::dvec2>& waypoints, double dt,
                                        double vMax = 0.3, double wMax = 1.0);

// Odometry that over-reads distance by `scaleError` and drifts in yaw by `yawDriftPerMetre` (rad/m),
// plus small Gaussian noise; starts at the identity in its own frame.
std::vector<core::Pose> driftingOdometry(const std::vector<core::Pose>& truePoses, double scaleError,
                                         double yawDriftPerMetre, unsigned long long seed);

}  // namespace bsvr::test
