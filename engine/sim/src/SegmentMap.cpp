#include "bsvr/sim/SegmentMap.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace bsvr::sim {

std::vector<Segment2> sliceMesh(const core::Mesh& mesh, double height) {
  std::vector<Segment2> out;
  const auto& pos = mesh.positions;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    glm::dvec3 p[3];
    double d[3];
    bool above[3];
    for (int k = 0; k < 3; ++k) {
      p[k] = glm::dvec3(pos[mesh.indices[t + k]]);
      d[k] = p[k].z - height;
      above[k] = d[k] >= 0.0;  // on the plane counts as above: a consistent tie-break
    }
    if (above[0] == above[1] && above[1] == above[2]) continue;
    glm::dvec2 cut[2];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
      const int j = (k + 1) % 3;
      if (above[k] == above[j]) continue;
      const double s = d[k] / (d[k] - d[j]);
      const glm::dvec3 q = p[k] + s * (p[j] - p[k]);
      cut[n++] = {q.x, q.y};
    }
    if (n == 2 && glm::length(cut[1] - cut[0]) > 0.0) out.push_back({cut[0], cut[1]});
  }
  return out;
}

SegmentMap::SegmentMap(std::vector<Segment2> segments, double cellSize)
    : m_segments(std::move(segments)), m_cell(cellSize) {
  BSVR_ASSERT(cellSize > 0.0, "SegmentMap(): cell size must be positive");
  if (m_segments.empty()) return;
  glm::dvec2 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (const auto& s : m_segments) {
    lo = glm::min(lo, glm::min(s.a, s.b));
    hi = glm::max(hi, glm::max(s.a, s.b));
  }
  m_origin = lo - glm::dvec2(m_cell);
  m_nx = static_cast<int>(std::ceil((hi.x - m_origin.x) / m_cell)) + 2;
  m_ny = static_cast<int>(std::ceil((hi.y - m_origin.y) / m_cell)) + 2;
  // Each segment goes into every cell its bounding box overlaps (slightly conservative, exact tests
  // happen on the segments themselves).
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(m_nx) * m_ny);
  for (std::uint32_t i = 0; i < m_segments.size(); ++i) {
    const auto& s = m_segments[i];
    const glm::dvec2 a = (glm::min(s.a, s.b) - m_origin) / m_cell, b = (glm::max(s.a, s.b) - m_origin) / m_cell;
    const int x0 = std::clamp(static_cast<int>(std::floor(a.x)), 0, m_nx - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(a.y)), 0, m_ny - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor(b.x)), 0, m_nx - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor(b.y)), 0, m_ny - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells[static_cast<std::size_t>(y) * m_nx + x].push_back(i);
  }
  m_cellStart.assign(cells.size() + 1, 0);
  for (std::size_t c = 0; c < cells.size(); ++c) m_cellStart[c + 1] = m_cellStart[c] + cells[c].size();
  m_items.reserve(m_cellStart.back());
  for (const auto& c : cells) m_items.insert(m_items.end(), c.begin(), c.end());
}

namespace {
double cross(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; }

// Ray origin + t dir against segment [a, b]: t >= 0 or nothing.
std::optional<double> raySegment(const glm::dvec2& o, const glm::dvec2& dir, const Segment2& s) {
  const glm::dvec2 e = s.b - s.a;
  const double denom = cross(dir, e);
  if (denom == 0.0) return std::nullopt;  // parallel: a grazing beam sees the neighbouring segments
  const glm::dvec2 w = s.a - o;
  const double t = cross(w, e) / denom;
  const double u = cross(w, dir) / denom;
  if (t < 0.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

double pointSegmentDistance(const glm::dvec2& p, const Segment2& s) {
  const glm::dvec2 e = s.b - s.a;
  const double len2 = glm::dot(e, e);
  const double u = len2 > 0.0 ? std::clamp(glm::dot(p - s.a, e) / len2, 0.0, 1.0) : 0.0;
  return glm::length(p - (s.a + u * e));
}
}  // namespace

std::optional<double> SegmentMap::castRay(const glm::dvec2& origin, const glm::dvec2& dir, double maxRange) const {
  if (m_segments.empty()) return std::nullopt;
  // Clip the ray to the grid box, then walk its cells in order (Amanatides-Woo); the first cell
  // holding a hit closer than the cell's exit distance ends the walk.
  const glm::dvec2 lo = m_origin, hi = m_origin + m_cell * glm::dvec2(m_nx, m_ny);
  double tEnter = 0.0, tExit = maxRange;
  for (int k = 0; k < 2; ++k) {
    if (dir[k] == 0.0) {
      if (origin[k] < lo[k] || origin[k] >= hi[k]) return std::nullopt;
      continue;
    }
    double t0 = (lo[k] - origin[k]) / dir[k], t1 = (hi[k] - origin[k]) / dir[k];
    if (t0 > t1) std::swap(t0, t1);
    tEnter = std::max(tEnter, t0);
    tExit = std::min(tExit, t1);
  }
  if (tEnter > tExit) return std::nullopt;
  const glm::dvec2 start = origin + dir * tEnter;
  int x = std::clamp(static_cast<int>(std::floor((start.x - lo.x) / m_cell)), 0, m_nx - 1);
  int y = std::clamp(static_cast<int>(std::floor((start.y - lo.y) / m_cell)), 0, m_ny - 1);
  const int stepX = dir.x > 0 ? 1 : -1, stepY = dir.y > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double dtX = dir.x != 0.0 ? m_cell / std::abs(dir.x) : inf;
  const double dtY = dir.y != 0.0 ? m_cell / std::abs(dir.y) : inf;
  double nextX = dir.x != 0.0 ? (lo.x + (x + (stepX > 0 ? 1 : 0)) * m_cell - origin.x) / dir.x : inf;
  double nextY = dir.y != 0.0 ? (lo.y + (y + (stepY > 0 ? 1 : 0)) * m_cell - origin.y) / dir.y : inf;
  double best = inf;
  while (true) {
    const std::size_t c = static_cast<std::size_t>(y) * m_nx + x;
    for (std::uint32_t k = m_cellStart[c]; k < m_cellStart[c + 1]; ++k)
      if (auto t = raySegment(origin, dir, m_segments[m_items[k]]); t && *t < best) best = *t;
    const double cellExit = std::min(nextX, nextY);
    if (best <= cellExit || cellExit > tExit) break;
    if (nextX < nextY) {
      x += stepX;
      nextX += dtX;
      if (x < 0 || x >= m_nx) break;
    } else {
      y += stepY;
      nextY += dtY;
      if (y < 0 || y >= m_ny) break;
    }
  }
  if (best <= maxRange) return best;
  return std::nullopt;
}

std::optional<double> SegmentMap::nearestWithin(const glm::dvec2& p, double radius) const {
  if (m_segments.empty()) return std::nullopt;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x - radius - m_origin.x) / m_cell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y - radius - m_origin.y) / m_cell)));
  const int x1 = std::min(m_nx - 1, static_cast<int>(std::floor((p.x + radius - m_origin.x) / m_cell)));
  const int y1 = std::min(m_ny - 1, static_cast<int>(std::floor((p.y + radius - m_origin.y) / m_cell)));
  double best = std::numeric_limits<double>::infinity();
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const std::size_t c = static_cast<std::size_t>(y) * m_nx + x;
      for (std::uint32_t k = m_cellStart[c]; k < m_cellStart[c + 1]; ++k)
        best = std::min(best, pointSegmentDistance(p, m_segments[m_items[k]]));
    }
  if (best <= radius) return best;
  return std::nullopt;
}

}  // namespace bsvr::sim
