// mapping/route: the camera coverage of the walls along a route. See Coverage.h.
#include "bsvr/mapping/route/Coverage.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "GridFrame.h"

namespace bsvr::mapping {

namespace {

// castRay's traversal (Amanatides-Woo) on cached states: the first Occupied or Unknown cell, in grid
// metres; false when the ray leaves the grid or runs past maxRange first.
bool firstBlocked(const detail::GridFrame& f, const std::vector<std::uint8_t>& st, const glm::dvec2& from,
                  const glm::dvec2& dir, double maxRange, int& hx, int& hy) {
  const double px = from.x / f.res, py = from.y / f.res;
  int x = static_cast<int>(std::floor(px)), y = static_cast<int>(std::floor(py));
  const double dx = dir.x, dy = dir.y;
  const int stepX = dx > 0 ? 1 : -1, stepY = dy > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  const double tdx = dx != 0 ? std::abs(1.0 / dx) : inf, tdy = dy != 0 ? std::abs(1.0 / dy) : inf;
  double tmx = dx != 0 ? ((dx > 0 ? (x + 1 - px) : (px - x)) * tdx) : inf;
  double tmy = dy != 0 ? ((dy > 0 ? (y + 1 - py) : (py - y)) * tdy) : inf;
  const double tEnd = maxRange / f.res;
  double t = 0;
  while (t <= tEnd) {
    if (x < 0 || y < 0 || x >= f.w || y >= f.h) return false;
    if (st[f.index(x, y)] != detail::kFree) {
      hx = x;
      hy = y;
      return true;
    }
    if (tmx < tmy) {
      t = tmx;
      tmx += tdx;
      x += stepX;
    } else {
      t = tmy;
      tmy += tdy;
      y += stepY;
    }
  }
  return false;
}

}  // namespace

CoverageResult computeCoverage(const core::OccupancyGrid& grid, const Route& route, const RouteOptions& o) {
  CoverageResult out;
  if (grid.empty() || route.positions.empty()) return out;
  const detail::GridFrame f(grid);
  const auto st = detail::cellStates(grid);
  const int W = f.w, H = f.h;
  out.wallState.assign(grid.cellCount(), 0);

  // The free region the route runs in (4-connected from its first position).
  std::vector<char> region(grid.cellCount(), 0);
  {
    int sx = 0, sy = 0;
    if (!f.cellOf(f.toGrid(route.positions.front()), sx, sy) || st[f.index(sx, sy)] != detail::kFree) return out;
    std::vector<int> stack{static_cast<int>(f.index(sx, sy))};
    region[stack[0]] = 1;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int cx = c % W, cy = c / W;
      const int nx[4] = {cx + 1, cx - 1, cx, cx}, ny[4] = {cy, cy, cy + 1, cy - 1};
      for (int k = 0; k < 4; ++k) {
        if (nx[k] < 0 || ny[k] < 0 || nx[k] >= W || ny[k] >= H) continue;
        const std::size_t ni = f.index(nx[k], ny[k]);
        if (region[ni] || st[ni] != detail::kFree) continue;
        region[ni] = 1;
        stack.push_back(static_cast<int>(ni));
      }
    }
  }
  // Wall cells, bucketed by 1 m squares for the range queries; faceMask: which 4-neighbours are free.
  const double bucket = 1.0;
  const int bw = static_cast<int>(std::ceil(W * f.res / bucket)) + 1, bh = static_cast<int>(std::ceil(H * f.res / bucket)) + 1;
  std::vector<std::vector<int>> buckets(static_cast<std::size_t>(bw) * bh);
  std::vector<std::uint8_t> faceMask(grid.cellCount(), 0);
  const int fx[4] = {1, -1, 0, 0}, fy[4] = {0, 0, 1, -1};
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = f.index(x, y);
      if (st[i] != detail::kOccupied) continue;
      std::uint8_t mask = 0;
      for (int k = 0; k < 4; ++k) {
        const int nx = x + fx[k], ny = y + fy[k];
        if (nx >= 0 && ny >= 0 && nx < W && ny < H && region[f.index(nx, ny)]) mask |= 1 << k;
      }
      if (!mask) continue;
      faceMask[i] = mask;
      out.wallState[i] = 1;
      ++out.total;
      const glm::dvec2 c = f.centre(x, y);
      buckets[static_cast<std::size_t>(c.y / bucket) * bw + static_cast<std::size_t>(c.x / bucket)].push_back(
          static_cast<int>(i));
    }

  const double halfFov = 0.5 * o.cameraHorizontalFov * M_PI / 180.0;
  const double cosHalf = std::cos(halfFov);
  auto view = [&](const glm::dvec2& cam, double heading) {
    ++out.poses;
    const glm::dvec2 fwd(std::cos(heading), std::sin(heading));
    const int b0x = std::max(0, static_cast<int>((cam.x - o.cameraRange) / bucket));
    const int b1x = std::min(bw - 1, static_cast<int>((cam.x + o.cameraRange) / bucket));
    const int b0y = std::max(0, static_cast<int>((cam.y - o.cameraRange) / bucket));
    const int b1y = std::min(bh - 1, static_cast<int>((cam.y + o.cameraRange) / bucket));
    for (int by = b0y; by <= b1y; ++by)
      for (int bx = b0x; bx <= b1x; ++bx)
        for (int ci : buckets[static_cast<std::size_t>(by) * bw + bx]) {
          if (out.wallState[ci] == 2) continue;
          const int x = ci % W, y = ci / W;
          const glm::dvec2 v = f.centre(x, y) - cam;
          const double d = glm::length(v);
          if (d > o.cameraRange || d < o.cameraMinRange || d <= 0) continue;
          const glm::dvec2 u = v / d;
          if (glm::dot(u, fwd) < cosHalf) continue;
          int hx = -1, hy = -1;
          if (!firstBlocked(f, st, cam, u, d + f.res, hx, hy)) continue;
          bool seen = hx == x && hy == y;
          if (!seen && std::abs(hx - x) <= 1 && std::abs(hy - y) <= 1) {
            for (int k = 0; k < 4 && !seen; ++k)
              seen = (faceMask[ci] & (1 << k)) && (fx[k] * -u.x + fy[k] * -u.y) > 0;
          }
          if (seen) {
            out.wallState[ci] = 2;
            ++out.seen;
          }
        }
  };
  const double step = std::max(1e-3, o.coverageSampleStep);
  const double turnStep = std::max(0.1, o.coverageTurnStep) * M_PI / 180.0;
  std::vector<glm::dvec2> pts;
  for (const auto& p : route.positions) pts.push_back(f.toGrid(p));
  double heading = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const glm::dvec2 d = pts[k + 1] - pts[k];
    const double len = glm::length(d);
    if (len < 1e-9) continue;
    const double h = std::atan2(d.y, d.x);
    if (!std::isnan(heading)) {  // turning in place at pts[k]
      double delta = std::remainder(h - heading, 2 * M_PI);
      const int n = static_cast<int>(std::ceil(std::abs(delta) / turnStep));
      for (int m = 1; m < n; ++m) view(pts[k], heading + delta * m / n);
    }
    heading = h;
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int m = 0; m < n; ++m) view(pts[k] + d * (static_cast<double>(m) / n), h);
  }
  if (!std::isnan(heading)) view(pts.back(), heading);
  out.ratio = out.total ? static_cast<double>(out.seen) / static_cast<double>(out.total) : 0.0;
  return out;
}

}  // namespace bsvr::mapping
