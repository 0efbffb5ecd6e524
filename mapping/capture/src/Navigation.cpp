#include "bsvr/mapping/capture/Navigation.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace bsvr::mapping {

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();

// 1D squared distance transform of Felzenszwalb & Huttenlocher (2012), in place over f (n values).
void distanceTransform1D(std::vector<float>& f, std::vector<float>& d, std::vector<int>& v, std::vector<float>& z) {
  const int n = static_cast<int>(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    if (f[q] == kInf && f[v[k]] == kInf) continue;  // both infinite: keep the current parabola
    float s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0f * q - 2.0f * v[k]);
    while (s <= z[k]) {
      --k;
      s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0f * q - 2.0f * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = f[v[k]] == kInf ? kInf : (q - v[k]) * (q - v[k]) + f[v[k]];
  }
  f.swap(d);
}

struct Cell {
  int x, y;
};
}  // namespace

ClearanceMap::ClearanceMap(const core::OccupancyGrid& grid) : m_grid(&grid), m_width(grid.width()), m_height(grid.height()) {
  // The grid is padded by one blocked ring so that the outside counts as not free.
  const int w = m_width + 2, h = m_height + 2;
  std::vector<float> g(static_cast<std::size_t>(w) * h, 0.0f);
  for (int y = 0; y < m_height; ++y)
    for (int x = 0; x < m_width; ++x)
      g[static_cast<std::size_t>(y + 1) * w + x + 1] = grid.state(x, y) == core::CellState::Free ? kInf : 0.0f;
  const int n = std::max(w, h);
  std::vector<float> f, d(n), z(n + 1);
  std::vector<int> v(n);
  for (int x = 0; x < w; ++x) {
    f.assign(h, 0.0f);
    for (int y = 0; y < h; ++y) f[y] = g[static_cast<std::size_t>(y) * w + x];
    d.resize(h);
    distanceTransform1D(f, d, v, z);
    for (int y = 0; y < h; ++y) g[static_cast<std::size_t>(y) * w + x] = f[y];
  }
  for (int y = 0; y < h; ++y) {
    f.assign(g.begin() + static_cast<std::ptrdiff_t>(y) * w, g.begin() + static_cast<std::ptrdiff_t>(y + 1) * w);
    d.resize(w);
    distanceTransform1D(f, d, v, z);
    std::copy(f.begin(), f.end(), g.begin() + static_cast<std::ptrdiff_t>(y) * w);
  }
  m_distance.resize(static_cast<std::size_t>(m_width) * m_height);
  const double r = grid.resolution();
  for (int y = 0; y < m_height; ++y)
    for (int x = 0; x < m_width; ++x)
      m_distance[static_cast<std::size_t>(y) * m_width + x] =
          static_cast<float>(std::sqrt(g[static_cast<std::size_t>(y + 1) * w + x + 1]) * r);
}

double ClearanceMap::at(const glm::dvec2& world) const {
  int x, y;
  if (!m_grid->worldToCell(world, x, y)) return 0.0;
  return at(x, y);
}

bool ClearanceMap::segmentClear(const glm::dvec2& a, const glm::dvec2& b, double clearance) const {
  const double len = glm::length(b - a);
  const int steps = std::max(1, static_cast<int>(std::ceil(len / (0.5 * m_grid->resolution()))));
  for (int i = 0; i <= steps; ++i)
    if (at(a + (b - a) * (static_cast<double>(i) / steps)) < clearance) return false;
  return true;
}

namespace {

// Dijkstra over 8-connected cells with clearance; returns the parent map and distances.
struct Search {
  std::vector<float> dist;
  std::vector<int> parent;
};

Search dijkstra(const ClearanceMap& map, int sx, int sy, double clearance) {
  const core::OccupancyGrid& g = map.grid();
  const int w = g.width(), h = g.height();
  Search s;
  s.dist.assign(static_cast<std::size_t>(w) * h, kInf);
  s.parent.assign(static_cast<std::size_t>(w) * h, -1);
  using Item = std::pair<float, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  const int start = sy * w + sx;
  s.dist[start] = 0.0f;
  open.push({0.0f, start});
  static const int dx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static const int dy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  static const float cost[8] = {1, 1, 1, 1, 1.41421356f, 1.41421356f, 1.41421356f, 1.41421356f};
  const float res = static_cast<float>(g.resolution());
  while (!open.empty()) {
    const auto [d, c] = open.top();
    open.pop();
    if (d > s.dist[c]) continue;
    const int cx = c % w, cy = c / w;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + dx[k], ny = cy + dy[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
      if (map.at(nx, ny) < clearance) continue;
      const int n = ny * w + nx;
      const float nd = d + cost[k] * res;
      if (nd < s.dist[n]) {
        s.dist[n] = nd;
        s.parent[n] = c;
        open.push({nd, n});
      }
    }
  }
  return s;
}

double pathLength(const glm::dvec2& from, const std::vector<glm::dvec2>& waypoints) {
  double len = 0.0;
  glm::dvec2 prev = from;
  for (const glm::dvec2& w : waypoints) {
    len += glm::length(w - prev);
    prev = w;
  }
  return len;
}

PathPlan tracePath(const ClearanceMap& map, const Search& s, int goal, const glm::dvec2& from, double clearance) {
  const core::OccupancyGrid& g = map.grid();
  std::vector<glm::dvec2> cells;
  for (int c = goal; c >= 0; c = s.parent[c]) cells.push_back(g.cellCentre(c % g.width(), c / g.width()));
  std::reverse(cells.begin(), cells.end());
  // Shortcut: from the current point, extend the straight segment along the cell path for as long as
  // it keeps the clearance, then start the next one there.
  PathPlan plan;
  glm::dvec2 current = from;
  std::size_t i = 0;
  while (i < cells.size()) {
    std::size_t best = i;
    while (best + 1 < cells.size() && map.segmentClear(current, cells[best + 1], clearance * 0.999)) ++best;
    plan.waypoints.push_back(cells[best]);
    current = cells[best];
    i = best + 1;
  }
  plan.length = pathLength(from, plan.waypoints);
  return plan;
}

}  // namespace

core::Result<PathPlan> planPath(const ClearanceMap& map, const glm::dvec2& from, const glm::dvec2& to, double clearance) {
  const core::OccupancyGrid& g = map.grid();
  int sx, sy, gx, gy;
  if (!g.worldToCell(from, sx, sy)) return core::fail("mapping::planPath(): start ({:.2f}, {:.2f}) is outside the map", from.x, from.y);
  if (!g.worldToCell(to, gx, gy)) return core::fail("mapping::planPath(): goal ({:.2f}, {:.2f}) is outside the map", to.x, to.y);
  if (map.at(sx, sy) < clearance)
    return core::fail("mapping::planPath(): start ({:.2f}, {:.2f}) has {:.2f} m clearance, {:.2f} m needed", from.x, from.y,
                      map.at(sx, sy), clearance);
  if (map.at(gx, gy) < clearance)
    return core::fail("mapping::planPath(): goal ({:.2f}, {:.2f}) has {:.2f} m clearance, {:.2f} m needed", to.x, to.y,
                      map.at(gx, gy), clearance);
  const Search s = dijkstra(map, sx, sy, clearance);
  const int goal = gy * g.width() + gx;
  if (s.dist[goal] == kInf)
    return core::fail("mapping::planPath(): no path from ({:.2f}, {:.2f}) to ({:.2f}, {:.2f}) with {:.2f} m clearance", from.x,
                      from.y, to.x, to.y, clearance);
  PathPlan plan = tracePath(map, s, goal, from, clearance);
  if (!plan.waypoints.empty()) {  // end exactly at the requested point, not at its cell centre
    plan.waypoints.back() = to;
    plan.length = pathLength(from, plan.waypoints);
  }
  return plan;
}

std::optional<FrontierGoal> nearestFrontier(const ClearanceMap& map, const glm::dvec2& robot, const FrontierOptions& o,
                                            const std::vector<glm::dvec2>& unreachableGoals) {
  const core::OccupancyGrid& g = map.grid();
  const int w = g.width(), h = g.height();
  int rx, ry;
  if (!g.worldToCell(robot, rx, ry)) return std::nullopt;
  // Frontier cells: free cells with an unknown 4-neighbour; clustered 8-connected.
  std::vector<int> cluster(static_cast<std::size_t>(w) * h, -1);
  std::vector<std::size_t> clusterSize;
  auto isFrontier = [&](int x, int y) {
    if (g.state(x, y) != core::CellState::Free) return false;
    const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
    for (int k = 0; k < 4; ++k)
      if (g.contains(nx[k], ny[k]) && g.state(nx[k], ny[k]) == core::CellState::Unknown) return true;
    return false;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (cluster[y * w + x] >= 0 || !isFrontier(x, y)) continue;
      const int id = static_cast<int>(clusterSize.size());
      clusterSize.push_back(0);
      std::vector<Cell> stack{{x, y}};
      cluster[y * w + x] = id;
      while (!stack.empty()) {
        const Cell c = stack.back();
        stack.pop_back();
        ++clusterSize[id];
        for (int ddy = -1; ddy <= 1; ++ddy)
          for (int ddx = -1; ddx <= 1; ++ddx) {
            const int nx = c.x + ddx, ny = c.y + ddy;
            if (!g.contains(nx, ny) || cluster[ny * w + nx] >= 0 || !isFrontier(nx, ny)) continue;
            cluster[ny * w + nx] = id;
            stack.push_back({nx, ny});
          }
      }
    }
  if (clusterSize.empty()) return std::nullopt;
  // Goal mask: traversable cells within viewRadius of a frontier cell of a useful cluster.
  const int radius = static_cast<int>(std::ceil(o.viewRadius / g.resolution()));
  std::vector<int> goalCluster(static_cast<std::size_t>(w) * h, -1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int id = cluster[y * w + x];
      if (id < 0 || clusterSize[id] < o.minClusterCells) continue;
      for (int ddy = -radius; ddy <= radius; ++ddy)
        for (int ddx = -radius; ddx <= radius; ++ddx) {
          const int nx = x + ddx, ny = y + ddy;
          if (!g.contains(nx, ny) || ddx * ddx + ddy * ddy > radius * radius) continue;
          if (goalCluster[ny * w + nx] < 0) goalCluster[ny * w + nx] = id;
        }
    }
  if (map.at(rx, ry) < o.clearance) {
    // The robot may sit closer to a wall than the planning clearance; start from the nearest cell
    // with enough clearance.
    double best = std::numeric_limits<double>::infinity();
    const int r = static_cast<int>(std::ceil(1.0 / g.resolution()));
    int bx = -1, by = -1;
    for (int ddy = -r; ddy <= r; ++ddy)
      for (int ddx = -r; ddx <= r; ++ddx) {
        const int nx = rx + ddx, ny = ry + ddy;
        if (!g.contains(nx, ny) || map.at(nx, ny) < o.clearance) continue;
        const double d = ddx * ddx + ddy * ddy;
        if (d < best) {
          best = d;
          bx = nx;
          by = ny;
        }
      }
    if (bx < 0) return std::nullopt;
    rx = bx;
    ry = by;
  }
  const Search s = dijkstra(map, rx, ry, o.clearance);
  int bestCell = -1;
  double bestCost = std::numeric_limits<double>::infinity();
  const double skipRadius = std::max(o.viewRadius, o.visitedRadius);
  for (int c = 0; c < w * h; ++c) {
    if (goalCluster[c] < 0 || s.dist[c] == kInf) continue;
    const double gain =
        o.gainPerMetre * std::min(o.maxGainMetres, static_cast<double>(clusterSize[goalCluster[c]]) * g.resolution());
    const double cost = s.dist[c] - gain;
    if (cost >= bestCost) continue;
    const glm::dvec2 p = g.cellCentre(c % w, c / w);
    if (glm::length(p - robot) < o.minGoalDistance) continue;
    bool skip = false;
    for (const glm::dvec2& u : unreachableGoals)
      if (glm::length(u - p) < skipRadius) skip = true;
    if (skip) continue;
    bestCost = cost;
    bestCell = c;
  }
  if (bestCell < 0) return std::nullopt;
  FrontierGoal goal;
  goal.position = g.cellCentre(bestCell % w, bestCell / w);
  goal.frontierCells = clusterSize[goalCluster[bestCell]];
  goal.pathLength = s.dist[bestCell];
  goal.path = tracePath(map, s, bestCell, robot, o.clearance);
  return goal;
}

std::size_t frontierCellsNear(const core::OccupancyGrid& g, const glm::dvec2& point, double radius) {
  int cx, cy;
  if (g.empty() || !g.worldToCell(point, cx, cy)) return 0;
  const int r = static_cast<int>(std::ceil(radius / g.resolution()));
  std::size_t n = 0;
  for (int y = cy - r; y <= cy + r; ++y)
    for (int x = cx - r; x <= cx + r; ++x) {
      if (!g.contains(x, y) || glm::length(g.cellCentre(x, y) - point) > radius) continue;
      if (g.state(x, y) != core::CellState::Free) continue;
      const int nx[4] = {x + 1, x - 1, x, x}, ny[4] = {y, y, y + 1, y - 1};
      for (int k = 0; k < 4; ++k)
        if (g.contains(nx[k], ny[k]) && g.state(nx[k], ny[k]) == core::CellState::Unknown) {
          ++n;
          break;
        }
    }
  return n;
}

DriveCommand followStep(const core::Pose& pose, const glm::dvec2& target, const FollowerOptions& o) {
  DriveCommand cmd;
  const glm::dvec2 p(pose.translation());
  const glm::dvec2 d = target - p;
  const double dist = glm::length(d);
  if (dist <= o.arriveTolerance) {
    cmd.arrived = true;
    return cmd;
  }
  double err = std::atan2(d.y, d.x) - pose.yaw();
  err = std::atan2(std::sin(err), std::cos(err));
  cmd.omega = std::clamp(o.headingGain * err, -o.maxTurnRate, o.maxTurnRate);
  if (std::abs(err) < o.turnInPlaceAbove) {
    const double ramp = std::clamp(dist / o.slowDownDistance, 0.15, 1.0);
    cmd.v = o.maxSpeed * ramp * std::cos(err);
  }
  return cmd;
}

}  // namespace bsvr::mapping
