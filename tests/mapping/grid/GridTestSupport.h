// Shared fixtures of the grid-mapping tests: the box room and the sample office as true grids (a fine
// 1 cm one to ray-cast, the 5 cm one a map is compared with or localised on), a simulated drive
// through each (true poses, drifting odometry, scans), and the map-vs-truth scores.
#pragma once
#include <glm/vec2.hpp>

#include <vector>

#include "ScanSimulator.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::test {

struct World {
  core::OccupancyGrid fine;    // 1 cm, ray-cast by the scan simulator
  core::OccupancyGrid coarse;  // 5 cm, the reference map
};

// An 8 m x 6 m room (walls 0.2 m) with a pillar and a partial wall, placed so that no rotation or
// mirror maps the room onto itself (global localisation has one answer).
const World& boxRoom();
// The sample office (assets/buildings/office) generated at 1 cm and 5 cm.
const World& office();

struct Drive {
  std::vector<core::Pose> truth;               // every keepEvery * 0.1 s
  std::vector<core::Pose> odometry;            // same instants, odometry frame (integrated at 10 Hz)
  std::vector<std::vector<core::LaserScan>> scans;
  std::vector<ScanSimulator::Beam> trueBeams;  // noise-free returns (every 4th beam of every scan)
  double length = 0.0;                         // metres travelled over the kept steps
};
struct DriveOptions {
  int keepEvery = 1;          // keep (and scan) every n-th 0.1 s step: the ray casting is the slow part
  std::size_t maxSteps = 0;   // stop after this many kept steps (0 = the whole route)
  double scaleError = 0.03;   // odometry over-reads distance by 3 %
  double yawDriftPerMetre = 0.01745;  // and drifts 1 degree per metre
};
Drive simulateDrive(const World& world, const core::Pose& start, const std::vector<glm::dvec2>& waypoints,
                    unsigned long long seed, const DriveOptions& options = {});

// The office route of the localisation tests (~30 m: corridor, office B, kitchen).
const std::vector<glm::dvec2>& officeRoute();
inline core::Pose officeStart() { return core::Pose::fromXYYaw(1.5, 6.0, 0.0); }

// The whole office route at 10 Hz (simulated once per process).
const Drive& officeDrive();

struct MapScore {
  double precision = 0.0;        // mapped Occupied cells within one cell of a true Occupied cell
  double recall = 0.0;           // observed true wall-surface cells within one cell of a mapped Occupied cell
  std::size_t observedSurface = 0, surface = 0;  // observed / all true wall-surface cells
  double freeAsFree = 0.0;       // true free cells (2+ cells from a wall) crossed by a true beam: share mapped Free
  double freeAsOccupied = 0.0;   // ... share mapped Occupied
  std::size_t mappedOccupied = 0;
};
MapScore scoreMap(const core::OccupancyGrid& mapped, const core::OccupancyGrid& truth,
                  const std::vector<ScanSimulator::Beam>& trueBeams);

}  // namespace bsvr::test
