// engine/core: 2D segment predicates shared by the modules that validate polygons (floor plans in
// engine/crowd, plane outlines in mapping/polygon).
#pragma once
#include <glm/vec2.hpp>

#include <algorithm>

namespace bsvr::core {

// Segments (a, b) and (c, d) cross or touch, collinear overlaps included (orientation tests with a
// 1e-12 tolerance). Callers that share endpoints between adjacent edges exclude those pairs.
inline bool segmentsIntersect(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, const glm::dvec2& d) {
  auto orient = [](const glm::dvec2& p, const glm::dvec2& q, const glm::dvec2& r) {
    const double v = (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    return (v > 1e-12) - (v < -1e-12);
  };
  auto onSeg = [](const glm::dvec2& p, const glm::dvec2& q, const glm::dvec2& r) {
    return std::min(p.x, q.x) - 1e-12 <= r.x && r.x <= std::max(p.x, q.x) + 1e-12 &&
           std::min(p.y, q.y) - 1e-12 <= r.y && r.y <= std::max(p.y, q.y) + 1e-12;
  };
  const int o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && onSeg(a, b, c)) return true;
  if (o2 == 0 && onSeg(a, b, d)) return true;
  if (o3 == 0 && onSeg(c, d, a)) return true;
  if (o4 == 0 && onSeg(c, d, b)) return true;
  return false;
}

}  // namespace bsvr::core
