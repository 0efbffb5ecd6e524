// mapping/route: how much of the walls the RGB-D camera sees along a route.
// Wall cells are Occupied cells with a Free 4-neighbour in the free region the route runs in (the
// 4-connected Free cells containing the route's first position). The camera sits at the robot's
// position looking along the direction of travel; poses are sampled every coverageSampleStep along
// each hop and every coverageTurnStep degrees while the robot turns in place at a node. A wall cell is
// seen when it is within [cameraMinRange, cameraRange] and the horizontal FOV of a pose and the ray
// from the camera to its centre stops at that cell, or at an 8-neighbour of it while the cell has a
// free 4-neighbour facing the camera (a grazing ray clips the neighbour first; the far face of a thin
// wall is not counted).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteGraph.h"

namespace bsvr::mapping {

struct CoverageResult {
  std::size_t seen = 0;
  std::size_t total = 0;
  double ratio = 0.0;            // seen / total (0 when total == 0)
  std::size_t poses = 0;         // camera poses evaluated
  // Per grid cell (grid.index(x, y)): 0 not a counted wall cell, 1 wall unseen, 2 wall seen.
  std::vector<std::uint8_t> wallState;
};

CoverageResult computeCoverage(const core::OccupancyGrid& grid, const Route& route, const RouteOptions& options);

}  // namespace bsvr::mapping
