#include "bsvr/core/OccupancyGrid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bsvr::core {

double probabilityToLogOdds(double p) {
  p = std::clamp(p, 1e-6, 1.0 - 1e-6);
  return std::log(p / (1.0 - p));
}

double logOddsToProbability(double l) { return 1.0 / (1.0 + std::exp(-l)); }

OccupancyGrid::OccupancyGrid(int width, int height, double resolution, const Pose& origin)
    : m_width(width), m_height(height), m_resolution(resolution), m_origin(origin),
      m_logOdds(static_cast<std::size_t>(width) * height, 0.0f) {
  BSVR_ASSERT(width >= 0 && height >= 0, "OccupancyGrid(): negative size");
  BSVR_ASSERT(resolution > 0.0, "OccupancyGrid(): resolution must be positive");
}

void OccupancyGrid::addLogOdds(int x, int y, float delta, float clampMin, float clampMax) {
  float& l = m_logOdds[index(x, y)];
  l = std::clamp(l + delta, clampMin, clampMax);
}

double OccupancyGrid::probability(int x, int y) const { return logOddsToProbability(logOdds(x, y)); }

void OccupancyGrid::setProbability(int x, int y, double p) {
  setLogOdds(x, y, static_cast<float>(probabilityToLogOdds(p)));
}

CellState OccupancyGrid::state(int x, int y) const {
  const double p = probability(x, y);
  if (p > occupiedThresh) return CellState::Occupied;
  if (p < freeThresh) return CellState::Free;
  return CellState::Unknown;
}

bool OccupancyGrid::worldToCell(const glm::dvec2& world, int& x, int& y) const {
  const glm::dvec3 local = m_origin.inverse().apply(glm::dvec3(world, 0.0));
  x = static_cast<int>(std::floor(local.x / m_resolution));
  y = static_cast<int>(std::floor(local.y / m_resolution));
  return contains(x, y);
}

glm::dvec2 OccupancyGrid::cellCentre(int x, int y) const {
  const glm::dvec3 w = m_origin.apply(glm::dvec3((x + 0.5) * m_resolution, (y + 0.5) * m_resolution, 0.0));
  return {w.x, w.y};
}

OccupancyGrid::Counts OccupancyGrid::counts() const {
  Counts c;
  for (int y = 0; y < m_height; ++y)
    for (int x = 0; x < m_width; ++x) switch (state(x, y)) {
        case CellState::Free: ++c.free; break;
        case CellState::Occupied: ++c.occupied; break;
        case CellState::Unknown: ++c.unknown; break;
      }
  return c;
}

GridRayHit castRay(const OccupancyGrid& grid, const glm::dvec2& from, const glm::dvec2& direction, double maxRange,
                   bool stopAtUnknown) {
  GridRayHit out;
  const double len = std::hypot(direction.x, direction.y);
  BSVR_ASSERT(len > 0.0, "castRay(): zero direction");
  // Work in the grid frame, in cell units.
  const Pose inv = grid.origin().inverse();
  const glm::dvec3 o = inv.apply(glm::dvec3(from, 0.0));
  const glm::dvec3 d3 = inv.rotate(glm::dvec3(direction / len, 0.0));
  const double res = grid.resolution();
  const double px = o.x / res, py = o.y / res, dx = d3.x, dy = d3.y;
  int x = static_cast<int>(std::floor(px)), y = static_cast<int>(std::floor(py));
  const int stepX = dx > 0 ? 1 : -1, stepY = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tDeltaX = dx != 0 ? std::abs(1.0 / dx) : inf;
  const double tDeltaY = dy != 0 ? std::abs(1.0 / dy) : inf;
  double tMaxX = dx != 0 ? ((dx > 0 ? (x + 1 - px) : (px - x)) * tDeltaX) : inf;
  double tMaxY = dy != 0 ? ((dy > 0 ? (y + 1 - py) : (py - y)) * tDeltaY) : inf;
  const double tEnd = maxRange / res;
  // state() without its exp(): compare log-odds with the thresholds' log-odds.
  const double occupiedL = probabilityToLogOdds(grid.occupiedThresh);
  const double freeL = probabilityToLogOdds(grid.freeThresh);
  double t = 0.0;
  while (t <= tEnd) {
    if (!grid.contains(x, y)) break;
    const double l = grid.logOdds(x, y);
    if (l > occupiedL || (stopAtUnknown && l >= freeL)) {
      out.hit = true;
      out.distance = t * res;
      out.x = x;
      out.y = y;
      return out;
    }
    if (tMaxX < tMaxY) {
      t = tMaxX;
      tMaxX += tDeltaX;
      x += stepX;
    } else {
      t = tMaxY;
      tMaxY += tDeltaY;
      y += stepY;
    }
  }
  out.distance = std::min(t, tEnd) * res;
  return out;
}

}  // namespace bsvr::core
