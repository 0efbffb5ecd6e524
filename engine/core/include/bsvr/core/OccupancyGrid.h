// engine/core: a 2D probabilistic occupancy grid in log-odds.
// Cell (0,0) is the lower-left cell, at the origin pose (as in ROS map_server, where the origin is
// the lower-left pixel of the image); rows grow along the origin's +y. A log-odds of 0 (p = 0.5) is
// the prior; a cell's state follows map_server's rule: occupied if p > occupiedThresh, free if
// p < freeThresh, unknown otherwise.
#pragma once
#include <glm/vec2.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bsvr/core/Assert.h"
#include "bsvr/core/Pose.h"

namespace bsvr::core {

enum class CellState : std::uint8_t { Free, Occupied, Unknown };

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  OccupancyGrid(int width, int height, double resolution, const Pose& origin = {});

  int width() const { return m_width; }
  int height() const { return m_height; }
  double resolution() const { return m_resolution; }
  const Pose& origin() const { return m_origin; }
  void setOrigin(const Pose& origin) { m_origin = origin; }
  std::size_t cellCount() const { return m_logOdds.size(); }
  bool empty() const { return m_logOdds.empty(); }

  double occupiedThresh = 0.65;
  double freeThresh = 0.196;

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < m_width && y < m_height; }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * m_width + x; }

  float logOdds(int x, int y) const { return m_logOdds[index(x, y)]; }
  void setLogOdds(int x, int y, float l) { m_logOdds[index(x, y)] = l; }
  void addLogOdds(int x, int y, float delta, float clampMin = -10.0f, float clampMax = 10.0f);
  double probability(int x, int y) const;
  void setProbability(int x, int y, double p);
  CellState state(int x, int y) const;
  const std::vector<float>& logOddsData() const { return m_logOdds; }

  // World point (metres, z ignored) -> cell containing it; false when outside the grid.
  bool worldToCell(const glm::dvec2& world, int& x, int& y) const;
  glm::dvec2 cellCentre(int x, int y) const;

  struct Counts {
    std::size_t free = 0, occupied = 0, unknown = 0;
  };
  Counts counts() const;

 private:
  int m_width = 0;
  int m_height = 0;
  double m_resolution = 0.05;
  Pose m_origin;
  std::vector<float> m_logOdds;
};

// A ray through the grid (Amanatides-Woo traversal, exact cell order). It stops at the first cell
// that is Occupied (or, with stopAtUnknown, Unknown) or when it leaves the grid or maxRange.
struct GridRayHit {
  bool hit = false;        // stopped by a blocking cell
  double distance = 0.0;   // metres to where the ray entered the blocking cell, or travelled
  int x = -1, y = -1;      // the blocking cell (valid when hit)
};
GridRayHit castRay(const OccupancyGrid& grid, const glm::dvec2& from, const glm::dvec2& direction, double maxRange,
                   bool stopAtUnknown = false);

double probabilityToLogOdds(double p);
double logOddsToProbability(double l);

}  // namespace bsvr::core
