// mapping/route: the route of the paper's section IV.C, Steps 1-7. See Route.h for the interpretations.
#include "bsvr/mapping/route/Route.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_set>

#include "GridFrame.h"

namespace bsvr::mapping {

namespace {

class Planner {
 public:
  Planner(const RouteGraph& g, const core::OccupancyGrid& grid, const RouteOptions& o)
      : m_g(g), m_grid(grid), m_o(o), m_frame(grid), m_searched(g.nodes.size(), 0) {
    m_boundary.resize(g.nodes.size());
    m_passage.resize(g.nodes.size());
    m_reach.resize(g.nodes.size());
    m_all.resize(g.nodes.size());
    for (const auto& e : g.edges) {
      const bool bA = g.nodes[e.a].type == RouteNodeType::B, bB = g.nodes[e.b].type == RouteNodeType::B;
      auto& list = e.type == RouteEdgeType::Reachable ? m_reach : (bA || bB) ? m_passage : m_boundary;
      list[e.a].push_back(e.b);
      list[e.b].push_back(e.a);
      m_all[e.a].push_back({e.b, e.length});
      m_all[e.b].push_back({e.a, e.length});
    }
  }

  double dist(int a, int b) const { return glm::length(m_g.nodes[a].position - m_g.nodes[b].position); }
  bool clearHop(const glm::dvec2& a, const glm::dvec2& b) const { return segmentClear(m_g, m_grid, a, b); }
  bool reachable(int a, int b) const {
    return dist(a, b) <= m_o.reachableDistance + 1e-9 && clearHop(m_g.nodes[a].position, m_g.nodes[b].position);
  }
  bool isB(int n) const { return m_g.nodes[n].type == RouteNodeType::B; }
  bool isC(int n) const { return m_g.nodes[n].type == RouteNodeType::C; }

  // Step 2: walk the boundary line from `start` over unsearched adjacent nodes (nearest first).
  std::vector<int> walk(int start) {
    std::vector<int> r{start};
    m_searched[start] = 1;
    int cur = start;
    while (true) {
      int best = -1;
      for (int n : m_boundary[cur])
        if (!m_searched[n] && (best < 0 || dist(cur, n) < dist(cur, best) ||
                               (dist(cur, n) == dist(cur, best) && n < best)))
          best = n;
      if (best < 0) break;
      m_searched[best] = 1;
      r.push_back(best);
      cur = best;
    }
    return r;
  }

  // Steps 2-4 on route r: candidates from its nodes to unsearched A/C nodes, detours R' inserted.
  void expand(std::vector<int>& r) {
    struct Cand {
      int from, to;
    };
    std::vector<Cand> cands;
    auto collect = [&](const std::vector<int>& nodes) {
      for (int ri : nodes)
        for (const auto* list : {&m_reach[ri], &m_boundary[ri]})
          for (int m : *list)
            if (!m_searched[m] && !isB(m)) cands.push_back({ri, m});
    };
    collect(r);
    while (true) {
      cands.erase(std::remove_if(cands.begin(), cands.end(), [&](const Cand& c) { return m_searched[c.to] != 0; }),
                  cands.end());
      if (cands.empty()) break;
      const auto best = std::min_element(cands.begin(), cands.end(), [&](const Cand& a, const Cand& b) {
        const double da = dist(a.from, a.to), db = dist(b.from, b.to);
        return da != db ? da < db : (a.from != b.from ? a.from < b.from : a.to < b.to);
      });
      const Cand c = *best;
      auto it = std::find(r.begin(), r.end(), c.from);
      BSVR_ASSERT(it != r.end(), "planRoute(): candidate anchor not on the route");
      const std::size_t i = static_cast<std::size_t>(it - r.begin());
      std::vector<int> rp = walk(c.to);
      collect(rp);
      // Smoothing: drop R'_0 (never a C node, which Step 6 needs) when the hop R_i -> R'_1 is reachable.
      if (rp.size() >= 2 && !isC(rp[0]) && reachable(r[i], rp[1])) {
        m_passedBy.push_back(rp[0]);
        for (auto& cc : cands)
          if (cc.from == rp[0]) cc.from = r[i];
        rp.erase(rp.begin());
      }
      r.insert(r.begin() + static_cast<std::ptrdiff_t>(i + 1), rp.begin(), rp.end());
    }
  }

  // Step 6's R'': from `from` (C or B) into the narrow space over unsearched passage nodes, ending at
  // a B (dead end) or at a C.
  std::vector<int> passageWalk(int from) {
    std::vector<int> r{from};
    int cur = from;
    m_endWasSearched = false;
    while (true) {
      int best = -1;
      for (int n : m_passage[cur])
        if (!m_searched[n] && (best < 0 || dist(cur, n) < dist(cur, best))) best = n;
      if (best < 0 && r.size() > 1)  // a found C at the far end ends the walk (case 3)
        for (int n : m_passage[cur])
          if (isC(n) && n != from && (best < 0 || dist(cur, n) < dist(cur, best))) best = n;
      if (best < 0) break;
      m_endWasSearched = m_searched[best] != 0;
      m_searched[best] = 1;
      r.push_back(best);
      cur = best;
      if (isC(cur)) break;
    }
    return r;
  }
  bool hasCandidates(const std::vector<int>& r) const {
    for (int ri : r)
      if (ri >= 0)
        for (const auto* list : {&m_reach[ri], &m_boundary[ri]})
          for (int m : *list)
            if (!m_searched[m] && (!isB(m) || list == &m_reach[ri])) return true;
    return false;
  }
  bool hasUnsearchedPassage(int n) const {
    return std::any_of(m_passage[n].begin(), m_passage[n].end(), [&](int m) { return !m_searched[m]; });
  }

  static double pathLength(const RouteGraph& g, const std::vector<int>& r, std::size_t a, std::size_t b) {
    double L = 0;
    for (std::size_t k = a; k < b; ++k) L += glm::length(g.nodes[r[k + 1]].position - g.nodes[r[k]].position);
    return L;
  }

  // Steps 5-6 over the route; B branches left over at junctions get an out-and-back excursion.
  void narrowSpaces(std::vector<int>& r) {
    bool changed = true;
    while (changed) {
      changed = false;
      for (std::size_t i = 0; i < r.size(); ++i) {
        const int node = r[i];
        if (node < 0) continue;
        if (!hasUnsearchedPassage(node)) {
          // Extension: a centre line that touches no A line (no C) but is reachable from the route gets an
          // out-and-back excursion like case 1.
          int m = -1;
          for (int q : m_reach[node])
            if (!m_searched[q] && isB(q) && (m < 0 || dist(node, q) < dist(node, m))) m = q;
          if (m < 0) continue;
          m_searched[m] = 1;
          std::vector<int> chain = passageWalk(m);
          std::vector<int> ins{node};
          ins.insert(ins.end(), chain.begin(), chain.end());
          for (std::size_t k = chain.size() - 1; k-- > 0;) ins.push_back(chain[k]);
          r.insert(r.begin() + static_cast<std::ptrdiff_t>(i), ins.begin(), ins.end());
          changed = true;
          break;
        }
        std::vector<int> rpp = passageWalk(node);
        const int end = rpp.back();
        const std::size_t n = rpp.size() - 1;
        std::vector<int> ins;
        const bool endOnRoute = std::find(r.begin(), r.end(), end) != r.end();
        if (!isC(end) || (m_endWasSearched && !endOnRoute)) {
          // Case 1: in and back out: R'' + inverted R'' without its 0th and nth node, before R_i.
          ins = rpp;
          for (std::size_t k = n; k-- > 1;) ins.push_back(rpp[k]);
          r.insert(r.begin() + static_cast<std::ptrdiff_t>(i), ins.begin(), ins.end());
        } else if (!m_endWasSearched) {
          // Case 2: unsearched C: Steps 2-4 from it give R'''; R''[0..n-1] + R''' + inverted R''[1..n-1].
          m_searched[end] = 0;  // walk() marks it again
          std::vector<int> r3 = walk(end);
          expand(r3);
          ins.assign(rpp.begin(), rpp.end() - 1);
          ins.insert(ins.end(), r3.begin(), r3.end());
          for (std::size_t k = n; k-- > 1;) ins.push_back(rpp[k]);
          r.insert(r.begin() + static_cast<std::ptrdiff_t>(i), ins.begin(), ins.end());
        } else {
          // Case 3: the far C is on the route at j. Paper: at the later of i, j go back along the route to
          // the earlier one and return through the passage; used unless going through the passage and
          // back (the same nodes) is shorter.
          const std::size_t j = static_cast<std::size_t>(std::find(r.begin(), r.end(), end) - r.begin());
          const std::size_t lo = std::min(i, j), hi = std::max(i, j);
          std::vector<int> inner(rpp.begin() + 1, rpp.end() - 1);  // B1..B_{n-1}, from r[i] towards r[j]
          if (i > j) std::reverse(inner.begin(), inner.end());     // now from r[lo] towards r[hi]
          const double back = pathLength(m_g, r, lo, hi);
          double through = 0;
          for (std::size_t k = 0; k < n; ++k) through += dist(rpp[k], rpp[k + 1]);
          // The way back along the route is taken only when it is short in stops as well as in metres:
          // copying a long stretch of route (which may already hold such copies) makes the route grow
          // geometrically on maps with many passages.
          if (back <= through && hi - lo <= 2 * n + 4) {
            for (std::size_t k = hi + 1; k-- > lo;) ins.push_back(r[k]);  // R_hi .. R_lo
            ins.insert(ins.end(), inner.begin(), inner.end());
            r.insert(r.begin() + static_cast<std::ptrdiff_t>(hi), ins.begin(), ins.end());
          } else {
            ins = rpp;  // C_i, B.., C_j, B.. back, then R_i
            for (std::size_t k = n; k-- > 1;) ins.push_back(rpp[k]);
            r.insert(r.begin() + static_cast<std::ptrdiff_t>(i), ins.begin(), ins.end());
          }
        }
        changed = true;
        break;  // indices moved: rescan
      }
    }
  }

  // Shortest path over the graph's edges (all clear), a -> b inclusive; empty when disconnected.
  std::vector<int> dijkstra(int a, int b) const {
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> d(m_g.nodes.size(), inf);
    std::vector<int> prev(m_g.nodes.size(), -1);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[a] = 0;
    q.push({0, a});
    while (!q.empty()) {
      const auto [du, u] = q.top();
      q.pop();
      if (du > d[u]) continue;
      if (u == b) break;
      for (const auto& [v, w] : m_all[u])
        if (du + w < d[v]) {
          d[v] = du + w;
          prev[v] = u;
          q.push({d[v], v});
        }
    }
    if (d[b] == inf) return {};
    std::vector<int> path;
    for (int v = b; v >= 0; v = prev[v]) path.push_back(v);
    std::reverse(path.begin(), path.end());
    return path;
  }

  // A* over traversable cells (8-connected), corners kept where the straight line is not clear.
  std::vector<glm::dvec2> gridPath(const glm::dvec2& aw, const glm::dvec2& bw) const {
    const auto& f = m_frame;
    int ax = 0, ay = 0, bx = 0, by = 0;
    if (!f.cellOf(f.toGrid(aw), ax, ay) || !f.cellOf(f.toGrid(bw), bx, by)) return {};
    const int W = f.w;
    const std::size_t N = static_cast<std::size_t>(W) * f.h;
    std::vector<float> gcost(N, std::numeric_limits<float>::infinity());
    std::vector<int> prev(N, -1);
    using Item = std::pair<float, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    auto h = [&](int x, int y) {
      const float dx = static_cast<float>(std::abs(x - bx)), dy = static_cast<float>(std::abs(y - by));
      return std::max(dx, dy) + 0.41421356f * std::min(dx, dy);
    };
    const int s = ay * W + ax, t = by * W + bx;
    gcost[s] = 0;
    q.push({h(ax, ay), s});
    while (!q.empty()) {
      const auto [fc, u] = q.top();
      q.pop();
      if (u == t) break;
      const int ux = u % W, uy = u / W;
      if (fc - h(ux, uy) > gcost[u] + 1e-3f) continue;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int vx = ux + dx, vy = uy + dy;
          if (vx < 0 || vy < 0 || vx >= W || vy >= f.h || !m_g.traversable(vx, vy)) continue;
          const int v = vy * W + vx;
          const float ng = gcost[u] + ((dx && dy) ? 1.41421356f : 1.0f);
          if (ng < gcost[v]) {
            gcost[v] = ng;
            prev[v] = u;
            q.push({ng + h(vx, vy), v});
          }
        }
    }
    if (prev[t] < 0 && s != t) return {};
    std::vector<glm::dvec2> cells;
    for (int v = t; v >= 0; v = prev[v]) cells.push_back(f.toWorld(f.centre(v % W, v / W)));
    std::reverse(cells.begin(), cells.end());
    cells.front() = aw;
    cells.back() = bw;
    std::vector<glm::dvec2> out{aw};
    std::size_t k = 0;
    while (k + 1 < cells.size()) {
      std::size_t far = k + 1;
      for (std::size_t m = cells.size() - 1; m > k + 1; --m)
        if (clearHop(cells[k], cells[m])) {
          far = m;
          break;
        }
      out.push_back(cells[far]);
      k = far;
    }
    return out;
  }

  const RouteGraph& m_g;
  const core::OccupancyGrid& m_grid;
  const RouteOptions& m_o;
  detail::GridFrame m_frame;
  std::vector<char> m_searched;
  std::vector<std::vector<int>> m_boundary, m_passage, m_reach;
  std::vector<std::vector<std::pair<int, double>>> m_all;
  std::vector<int> m_passedBy;
  bool m_endWasSearched = false;
};

}  // namespace

core::Result<Route> planRoute(const RouteGraph& graph, const core::OccupancyGrid& grid,
                              const std::optional<glm::dvec2>& start, const RouteOptions& options) {
  const char* fn = "mapping::planRoute()";
  if (graph.islandOfCell.empty() || graph.width != grid.width() || graph.height != grid.height())
    return core::fail("{}: the graph was not built on this grid ({} x {} cells)", fn, grid.width(), grid.height());
  if (graph.islands.empty()) return core::fail("{}: the grid has no traversable island", fn);
  Route route;
  int island = 0;
  if (start) {
    int x = 0, y = 0;
    if (!grid.worldToCell(*start, x, y))
      return core::fail("{}: start ({:.2f}, {:.2f}) lies outside the grid", fn, start->x, start->y);
    const core::CellState s = grid.state(x, y);
    if (s == core::CellState::Occupied)
      return core::fail("{}: start ({:.2f}, {:.2f}) is inside a wall (occupied cell {}, {})", fn, start->x, start->y,
                        x, y);
    if (s == core::CellState::Unknown)
      return core::fail("{}: start ({:.2f}, {:.2f}) is in unknown space (cell {}, {})", fn, start->x, start->y, x, y);
    island = graph.islandOfCell[grid.index(x, y)];
    if (island < 0)
      return core::fail("{}: start ({:.2f}, {:.2f}) is closer than the robot radius {} m to a wall or unknown space "
                        "(cell {}, {})",
                        fn, start->x, start->y, options.robotRadius, x, y);
  }
  // Step 1: the A node of the island nearest the start.
  int first = -1;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& n : graph.nodes) {
    if (n.island != island || n.type != RouteNodeType::A) continue;
    const double d = start ? glm::length(n.position - *start) : static_cast<double>(n.id);
    if (d < best) {
      best = d;
      first = n.id;
    }
  }
  if (first < 0)
    return core::fail("{}: island {} ({:.2f} m^2) has no A node: it is narrower than twice the wall distance {} m", fn,
                      island, graph.islands[island].area, options.wallDistance);
  route.island = island;

  Planner p(graph, grid, options);
  std::vector<int> r = p.walk(first);  // Step 2
  // Steps 3-4, then 5-6; nodes first reachable from inside a narrow space (B nodes are no anchors in
  // Steps 3-4 until Step 6 puts them on the route) get their detours in a further round.
  const std::size_t maxStops = 50 * graph.nodes.size() + 1000;
  do {
    p.expand(r);
    p.narrowSpaces(r);
    if (r.size() > maxStops)
      return core::fail("{}: the route grew past {} stops for {} nodes without converging (a bug: please report it "
                        "with the grid)", fn, maxStops, graph.nodes.size());
  } while (p.hasCandidates(r));
  // Hops that are not straight and clear: the shortest path over the graph, else over the grid.
  std::vector<int> ids;
  std::vector<glm::dvec2> pos;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (!ids.empty() && ids.back() == r[k]) continue;
    if (!ids.empty()) {
      const int a = ids.back(), b = r[k];
      if (!p.clearHop(graph.nodes[a].position, graph.nodes[b].position)) {
        const std::vector<int> path = p.dijkstra(a, b);
        if (path.size() >= 2) {
          for (std::size_t m = 1; m + 1 < path.size(); ++m) {
            ids.push_back(path[m]);
            pos.push_back(graph.nodes[path[m]].position);
          }
        } else {
          const auto via = p.gridPath(graph.nodes[a].position, graph.nodes[b].position);
          if (via.size() < 2) continue;  // b is cut off from a: skip it (reported as unvisited)
          for (std::size_t m = 1; m + 1 < via.size(); ++m) {
            ids.push_back(-1);
            pos.push_back(via[m]);
          }
        }
      }
    }
    ids.push_back(r[k]);
    pos.push_back(graph.nodes[r[k]].position);
  }
  // Step 7: the reverse pass.
  route.reverseFrom = ids.size() - 1;
  for (std::size_t k = ids.size() - 1; k-- > 0;) {
    ids.push_back(ids[k]);
    pos.push_back(pos[k]);
  }
  route.nodes = std::move(ids);
  route.positions = std::move(pos);
  for (std::size_t k = 1; k < route.positions.size(); ++k)
    route.length += glm::length(route.positions[k] - route.positions[k - 1]);
  route.passedBy = p.m_passedBy;
  std::vector<char> on(graph.nodes.size(), 0);
  for (int id : route.nodes)
    if (id >= 0) on[id] = 1;
  for (int id : route.passedBy) on[id] = 1;
  for (const auto& n : graph.nodes)
    if (n.island == island && !on[n.id]) route.unvisited.push_back(n.id);
  return route;
}

}  // namespace bsvr::mapping
