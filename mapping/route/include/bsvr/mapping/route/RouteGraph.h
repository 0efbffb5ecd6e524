// mapping/route: the route graph of the paper's section IV.B, built from an occupancy grid.
// It owns the distance-to-wall field (one k-d tree query per free cell), the traversable islands,
// the nodes (A on the iso-line where the wall distance equals RouteOptions::wallDistance, B on the
// centre line of passages too narrow for A nodes, C where such a centre line joins an A line) and
// the two kinds of edges (adjacent: consecutive nodes of one line; reachable: other nodes within
// reachableDistance with a straight, obstacle-free segment between them).
//
// Interpretations of the paper (the text leaves these open):
// - Traversable = a Free cell whose distance to the nearest obstacle (Occupied, Unknown, or outside
//   the grid) is at least robotRadius. With unknownIsWall (default) unknown space is also a "wall"
//   for the A/B/C geometry, so the robot keeps the same distance from unexplored space as from walls;
//   without it only Occupied cells are walls and nodes that fall too close to unknown are dropped.
// - A lines are traced with marching squares on the cell-centre distance field (the grid is padded
//   with obstacles, so every line is a closed loop), then resampled at nodeSpacing; where the chord
//   between two neighbours would leave the traversable space, a node is added in between.
// - B lines: a cell lies on a passage centre when its wall distance is below wallDistance and the
//   nearest wall points of it and of a neighbour cell lie on opposite sides (angle >= centreMinAngleDeg)
//   at the same distance (within centreTolerance): the discrete medial axis, thinned to one cell and
//   split into branches, each sampled at nodeSpacing.
// - C: each free end of a centre line is joined to the nearest point of an A line within
//   wallDistance + nodeSpacing (by a clear straight segment); that point becomes a C node, inserted
//   into the A loop, adjacent to its A neighbours and to the B end.
#pragma once
#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"

namespace bsvr::mapping {

struct RouteOptions {
  double wallDistance = 0.6;       // the A boundary: the robot runs along walls at this distance (m)
  double nodeSpacing = 1.0;        // A and B nodes every this many metres along their line
  double reachableDistance = 2.5;  // reachable edges join nodes closer than this (m)
  double robotRadius = 0.2;        // cells nearer than this to an obstacle are not traversable (m)
  double centreTolerance = 0.0;    // |d1 - d2| allowed on a passage centre (m); 0 = one cell (1.05 x resolution)
  double centreMinAngleDeg = 120;  // the two nearest walls of a centre cell are at least this far apart
  double minCentreLineLength = 0.15;  // shorter centre-line pieces (noise) are dropped (m)
  bool unknownIsWall = true;       // unknown cells count as walls for the A/B/C geometry
  // Coverage (computeCoverage): the RGB-D camera looks along the direction of travel.
  double cameraRange = 4.5;          // m
  double cameraMinRange = 0.5;       // nothing nearer is measured (Kinect-like), m
  double cameraHorizontalFov = 62.0; // degrees
  double coverageSampleStep = 0.1;   // poses every this many metres along a segment
  double coverageTurnStep = 5.0;     // degrees between poses while turning in place at a node
};

enum class RouteNodeType : std::uint8_t { A, B, C };
enum class RouteEdgeType : std::uint8_t { Adjacent, Reachable };
const char* toString(RouteNodeType type);  // "A" | "B" | "C"
const char* toString(RouteEdgeType type);  // "adjacent" | "reachable"

struct RouteNode {
  int id = 0;                   // index in RouteGraph::nodes
  RouteNodeType type = RouteNodeType::A;
  glm::dvec2 position{0.0};     // world metres
  int line = -1;                // A/C: the A loop it lies on; B: the centre-line branch
  int island = -1;              // RouteIsland::id of the traversable region it lies in
  double wallDistance = 0.0;    // distance to the nearest wall at the node (m)
};

struct RouteEdge {
  int a = 0, b = 0;  // node ids, a < b
  RouteEdgeType type = RouteEdgeType::Adjacent;
  double length = 0.0;
};

// A connected region (8-neighbourhood) of traversable cells.
struct RouteIsland {
  int id = 0;
  std::size_t cellCount = 0;
  double area = 0.0;                // m^2
  glm::dvec2 min{0.0}, max{0.0};    // world bounding box of its cell centres
  int nodeCount = 0;                // graph nodes inside it
};

struct RouteGraph {
  RouteOptions options;
  std::vector<RouteNode> nodes;
  std::vector<RouteEdge> edges;
  std::vector<RouteIsland> islands;  // largest first

  // Per grid cell (grid.index(x, y)); empty after readRouteJson.
  int width = 0, height = 0;
  std::vector<float> wallDistance;   // metres to the nearest wall; -1 for cells that are not Free
  std::vector<int> islandOfCell;     // RouteIsland::id, -1 where not traversable

  std::size_t count(RouteNodeType type) const;
  std::size_t count(RouteEdgeType type) const;
  // Neighbour ids of a node over edges of the given type (sorted); O(edges), for tests and tools.
  std::vector<int> neighbours(int node, RouteEdgeType type) const;
  bool traversable(int x, int y) const { return islandOfCell[static_cast<std::size_t>(y) * width + x] >= 0; }
};

// Fails with a clear message when the grid is empty, has no Free cells, has no traversable cell (all
// free space closer than robotRadius to an obstacle), when an option is out of range, or on cancel.
core::Result<RouteGraph> buildRouteGraph(const core::OccupancyGrid& grid, const RouteOptions& options,
                                         core::Progress& progress);

// True when a disc of robotRadius can move straight from a to b (world metres): every cell the
// segment passes is traversable in `graph` (which already keeps robotRadius from obstacles).
bool segmentClear(const RouteGraph& graph, const core::OccupancyGrid& grid, const glm::dvec2& a, const glm::dvec2& b);

}  // namespace bsvr::mapping
