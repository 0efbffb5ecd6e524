// mapping/route: the data-collection route of the paper's section IV.C (Steps 1-7) on a RouteGraph.
//
// Interpretations (the paper leaves these open):
// - Step 2 walks the boundary line it starts on (A and C nodes over adjacent edges, taking the nearest
//   unsearched neighbour); B nodes are entered only by Step 6. Unsearched nodes reachable (or adjacent)
//   from a searched route node become search candidates.
// - Step 3 inserts R' right after R_i; "delete R'_0 if R_{i-1} -> R'_1 is reachable" is read with the
//   node before R'_0 after the insertion (R_i): R'_0 is then only passed by, listed in Route::passedBy.
// - Step 6, case 3 (R''_n = C already on the route at j): at the later of i and j the route goes back
//   along itself to the earlier one and returns through the passage (the paper's "invert R_ij").
// - Step 6 also runs from B nodes (side branches of a centre line get an out-and-back excursion), and
//   a centre line with no C (it touches no A line) that is reachable from a route node gets one too.
//   Steps 3-6 repeat until no unsearched node is reachable from the route.
// - The robot drives straight between consecutive route nodes, so every hop must be obstacle-free
//   with clearance; a hop the steps produce that is not (e.g. the return from a detour R') is replaced
//   by the shortest path over the graph's clear edges (Dijkstra), or over traversable cells (A*) as a
//   last resort, whose corners appear as via points (node id -1).
// - Step 7 appends the reverse: route[reverseFrom + k] == route[reverseFrom - k].
#pragma once
#include <glm/vec2.hpp>

#include <cstddef>
#include <optional>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/route/RouteGraph.h"

namespace bsvr::mapping {

struct Route {
  std::vector<int> nodes;               // node ids in driving order; -1 = via point of a grid path
  std::vector<glm::dvec2> positions;    // world metres, one per entry of nodes
  std::size_t reverseFrom = 0;          // index where the reverse pass (Step 7) begins
  double length = 0.0;                  // metres along the polyline, both passes
  int island = -1;                      // the RouteIsland routed
  std::vector<int> passedBy;            // nodes searched but dropped by Step 3's smoothing
  std::vector<int> unvisited;           // island nodes the graph connects to nothing on the route
};

// start: the robot's position (world metres); without it the largest island is routed, starting at
// its lowest-id A node. Fails with the position named when the start is outside the grid, in a wall,
// in unknown space or too close to an obstacle, and when its island has no A node.
core::Result<Route> planRoute(const RouteGraph& graph, const core::OccupancyGrid& grid,
                              const std::optional<glm::dvec2>& start, const RouteOptions& options);

}  // namespace bsvr::mapping
