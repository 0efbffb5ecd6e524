// tests/crowd: small builders for floor plans written in code, shared by the crowd tests.
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "bsvr/crowd/Crowd.h"
#include "bsvr/crowd/FloorPlan.h"

namespace bsvr::crowd::test {

inline FloorPlan onePlan(std::vector<WalkableArea> walkable, std::vector<Exit> exits, std::string name = "test-plan",
                         std::vector<MeasurementLine> lines = {}, std::vector<Zone> zones = {}) {
  FloorPlan plan;
  plan.name = std::move(name);
  Level level;
  level.id = 0;
  level.walkable = std::move(walkable);
  level.exits = std::move(exits);
  level.lines = std::move(lines);
  level.zones = std::move(zones);
  plan.levels.push_back(std::move(level));
  return plan;
}

// Distance from p to the nearest wall of the level's walkable polygons (exact geometry), negative
// when p is outside every walkable area.
inline double exactWallDistance(const Level& level, const glm::dvec2& p) {
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& area : level.walkable) {
    double d = distanceToRing(area.outer, p);
    for (const auto& h : area.holes) d = std::min(d, distanceToRing(h, p));
    best = std::max(best, pointInArea(area, p) ? d : -d);
  }
  return best;
}

// n agents on a jittered lattice in [x0,x1]x[y0,y1], ids prefix0..prefixN-1.
inline std::vector<AgentDesc> agentsInBox(int n, double x0, double y0, double x1, double y1, const std::string& prefix,
                                          std::uint64_t seed = 7, double jitter = 0.15) {
  std::vector<AgentDesc> out;
  const double area = (x1 - x0) * (y1 - y0);
  const double spacing = std::sqrt(area / n);
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / spacing)));
  const int ny = std::max(1, static_cast<int>(std::ceil(static_cast<double>(n) / nx)));
  const double sx = (x1 - x0) / nx, sy = (y1 - y0) / ny;
  for (int k = 0; k < n; ++k) {
    const int ix = k % nx, iy = k / nx;
    AgentDesc a;
    a.id = prefix + std::to_string(k);
    const double jx = sampleDistribution(Distribution::uniform(-jitter, jitter), seed, 2 * k) * sx;
    const double jy = sampleDistribution(Distribution::uniform(-jitter, jitter), seed, 2 * k + 1) * sy;
    a.position = {x0 + (ix + 0.5) * sx + jx, y0 + (iy + 0.5) * sy + jy};
    out.push_back(a);
  }
  return out;
}

}  // namespace bsvr::crowd::test
