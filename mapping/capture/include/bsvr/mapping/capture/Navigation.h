// mapping/capture: how the capture robot gets around on its own grid — a clearance map (distance to
// the nearest occupied or unknown cell), shortest paths over cells with enough clearance (8-connected
// Dijkstra, then shortcut to straight segments that keep the clearance), frontier goals for
// exploration (the reachable spot from which unknown space can be seen at the least path cost, a
// larger frontier counting as a shorter way), and a turn-then-drive path follower under the
// platform's speed limits.
#pragma once
#include <glm/vec2.hpp>

#include <optional>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"

namespace bsvr::mapping {

// Distance (metres) from every cell centre to the nearest cell that is not Free (occupied or
// unknown), exact Euclidean; cells outside the grid count as not free.
class ClearanceMap {
 public:
  explicit ClearanceMap(const core::OccupancyGrid& grid);
  double at(int x, int y) const { return m_distance[static_cast<std::size_t>(y) * m_width + x]; }
  // Clearance of the cell containing `world`; 0 outside the grid.
  double at(const glm::dvec2& world) const;
  // Every point of the segment (sampled at half a cell) has at least `clearance`.
  bool segmentClear(const glm::dvec2& a, const glm::dvec2& b, double clearance) const;
  const core::OccupancyGrid& grid() const { return *m_grid; }

 private:
  const core::OccupancyGrid* m_grid;
  int m_width = 0, m_height = 0;
  std::vector<float> m_distance;
};

struct PathPlan {
  std::vector<glm::dvec2> waypoints;  // from the start (excluded) to the goal (included)
  double length = 0.0;                // metres along the waypoints
};

// Shortest path between two points over cells whose clearance is at least `clearance`; fails with
// a message when the start or goal has too little clearance or no path exists.
core::Result<PathPlan> planPath(const ClearanceMap& map, const glm::dvec2& from, const glm::dvec2& to, double clearance);

struct FrontierGoal {
  glm::dvec2 position{0.0};  // a reachable spot within `viewRadius` of the frontier
  std::size_t frontierCells = 0;  // size of the frontier cluster it looks at
  double pathLength = 0.0;
  PathPlan path;
};

struct FrontierOptions {
  double clearance = 0.25;     // metres from any obstacle or unknown cell
  double viewRadius = 0.6;     // a goal is a traversable cell this close to a frontier cell
  std::size_t minClusterCells = 8;  // smaller frontier clusters are noise
  double minGoalDistance = 0.3;     // goals closer than this to the robot are skipped
  // Information gain: a goal's cost is its path length minus gainPerMetre x the length of the
  // frontier cluster it looks at (capped at maxGainMetres), so a wide opening is worth a slightly
  // longer way than a sliver along a wall; nearby goals still come first (no back and forth).
  double gainPerMetre = 0.3;
  double maxGainMetres = 2.0;
  // Candidate spots within this distance of an unreachable (or already visited) goal are skipped.
  double visitedRadius = 1.0;
};

// The cheapest goal (path length less the gain above) from which an unexplored frontier can be
// seen; empty when exploration is complete (no reachable frontier cluster of useful size remains).
std::optional<FrontierGoal> nearestFrontier(const ClearanceMap& map, const glm::dvec2& robot, const FrontierOptions& options,
                                            const std::vector<glm::dvec2>& unreachableGoals = {});

// Frontier cells (Free with an Unknown 4-neighbour) within `radius` of `point`: exploration keeps a
// goal only while it still has something to show.
std::size_t frontierCellsNear(const core::OccupancyGrid& grid, const glm::dvec2& point, double radius);

struct FollowerOptions {
  double maxSpeed = 0.3;       // m/s
  double maxTurnRate = 1.0;    // rad/s
  double turnInPlaceAbove = 0.35;  // rad of heading error at which the robot stops and turns
  double headingGain = 2.0;    // omega = gain * heading error
  double arriveTolerance = 0.05;   // metres
  double slowDownDistance = 0.3;   // metres before a waypoint where the speed ramps down
};

struct DriveCommand {
  double v = 0.0, omega = 0.0;
  bool arrived = false;  // within arriveTolerance of the target
};

// One control step towards `target` from `pose` (planar base pose in the map frame).
DriveCommand followStep(const core::Pose& pose, const glm::dvec2& target, const FollowerOptions& options);

}  // namespace bsvr::mapping
