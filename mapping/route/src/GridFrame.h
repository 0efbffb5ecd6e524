// mapping/route (private): conversions between world metres and the grid frame (metres from the
// grid's lower-left corner along its axes), and the cached cell states the algorithms read.
#pragma once
#include <glm/vec2.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"

namespace bsvr::mapping::detail {

enum : std::uint8_t { kFree = 0, kOccupied = 1, kUnknown = 2 };

struct GridFrame {
  core::Pose origin, inverse;
  double res = 0.05;
  int w = 0, h = 0;

  explicit GridFrame(const core::OccupancyGrid& g)
      : origin(g.origin()), inverse(g.origin().inverse()), res(g.resolution()), w(g.width()), h(g.height()) {}
  glm::dvec2 toGrid(const glm::dvec2& world) const {
    const glm::dvec3 p = inverse.apply(glm::dvec3(world, 0.0));
    return {p.x, p.y};
  }
  glm::dvec2 toWorld(const glm::dvec2& gridM) const {
    const glm::dvec3 p = origin.apply(glm::dvec3(gridM, 0.0));
    return {p.x, p.y};
  }
  glm::dvec2 centre(int x, int y) const { return {(x + 0.5) * res, (y + 0.5) * res}; }
  bool cellOf(const glm::dvec2& gridM, int& x, int& y) const {
    x = static_cast<int>(std::floor(gridM.x / res));
    y = static_cast<int>(std::floor(gridM.y / res));
    return x >= 0 && y >= 0 && x < w && y < h;
  }
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * w + x; }
};

inline std::vector<std::uint8_t> cellStates(const core::OccupancyGrid& g) {
  std::vector<std::uint8_t> s(g.cellCount());
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const core::CellState c = g.state(x, y);
      s[g.index(x, y)] = c == core::CellState::Free ? kFree : c == core::CellState::Occupied ? kOccupied : kUnknown;
    }
  return s;
}

// Every cell a segment (grid metres) passes, sampled at a quarter cell, must satisfy `ok`.
template <class F>
bool segmentCells(const GridFrame& f, const glm::dvec2& a, const glm::dvec2& b, F&& ok) {
  const double len = std::hypot(b.x - a.x, b.y - a.y);
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * f.res))));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    int x = 0, y = 0;
    if (!f.cellOf(a + (b - a) * t, x, y) || !ok(x, y)) return false;
  }
  return true;
}

}  // namespace bsvr::mapping::detail
