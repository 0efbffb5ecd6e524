// mapping/route: building the route graph (paper IV.B). See RouteGraph.h for the interpretations.
#include "bsvr/mapping/route/RouteGraph.h"

#include <opencv2/core.hpp>
#include <opencv2/ximgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>

#include "GridFrame.h"
#include "KdTree2.h"

namespace bsvr::mapping {

using detail::GridFrame;
using detail::KdTree2;

const char* toString(RouteNodeType type) {
  switch (type) {
    case RouteNodeType::A: return "A";
    case RouteNodeType::B: return "B";
    case RouteNodeType::C: return "C";
  }
  return "?";
}

const char* toString(RouteEdgeType type) { return type == RouteEdgeType::Adjacent ? "adjacent" : "reachable"; }

std::size_t RouteGraph::count(RouteNodeType type) const {
  return static_cast<std::size_t>(
      std::count_if(nodes.begin(), nodes.end(), [&](const RouteNode& n) { return n.type == type; }));
}

std::size_t RouteGraph::count(RouteEdgeType type) const {
  return static_cast<std::size_t>(
      std::count_if(edges.begin(), edges.end(), [&](const RouteEdge& e) { return e.type == type; }));
}

std::vector<int> RouteGraph::neighbours(int node, RouteEdgeType type) const {
  std::vector<int> out;
  for (const auto& e : edges)
    if (e.type == type && (e.a == node || e.b == node)) out.push_back(e.a == node ? e.b : e.a);
  std::sort(out.begin(), out.end());
  return out;
}

bool segmentClear(const RouteGraph& graph, const core::OccupancyGrid& grid, const glm::dvec2& a, const glm::dvec2& b) {
  if (graph.islandOfCell.empty() || graph.width != grid.width() || graph.height != grid.height()) return false;
  const GridFrame f(grid);
  return detail::segmentCells(f, f.toGrid(a), f.toGrid(b), [&](int x, int y) { return graph.traversable(x, y); });
}

namespace {

constexpr std::array<int, 8> kDx{1, 1, 0, -1, -1, -1, 0, 1};
constexpr std::array<int, 8> kDy{0, 1, 1, 1, 0, -1, -1, -1};

// A polyline in grid metres with cumulative arc length.
struct Polyline {
  std::vector<glm::dvec2> p;
  std::vector<double> s;
  bool closed = false;

  void finish() {
    s.assign(p.size(), 0.0);
    for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + glm::length(p[i] - p[i - 1]);
  }
  double length() const {
    if (p.empty()) return 0.0;
    return s.back() + (closed ? glm::length(p.front() - p.back()) : 0.0);
  }
  glm::dvec2 at(double t) const {
    const double L = length();
    if (closed && L > 0) t = std::fmod(std::fmod(t, L) + L, L);
    if (t <= 0 || p.size() == 1) return p.front();
    if (t >= s.back()) {
      if (!closed || L <= s.back()) return p.back();
      const double u = (t - s.back()) / (L - s.back());
      return p.back() + (p.front() - p.back()) * u;
    }
    const auto it = std::upper_bound(s.begin(), s.end(), t);
    const std::size_t i = static_cast<std::size_t>(it - s.begin());
    const double seg = s[i] - s[i - 1];
    const double u = seg > 0 ? (t - s[i - 1]) / seg : 0.0;
    return p[i - 1] + (p[i] - p[i - 1]) * u;
  }
};

// Splits every pair of consecutive params whose chord is not clear (down to two cells of arc).
template <class Clear>
std::vector<double> subdivide(const Polyline& pl, std::vector<double> params, double minArc, Clear&& clear) {
  for (int pass = 0; pass < 8; ++pass) {
    std::vector<double> out;
    bool changed = false;
    const std::size_t n = params.size();
    const std::size_t pairs = pl.closed ? (n >= 2 ? n : 0) : (n >= 1 ? n - 1 : 0);
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back(params[i]);
      if (i >= pairs) continue;
      const double a = params[i];
      double b = params[(i + 1) % n];
      if (pl.closed && i + 1 == n) b += pl.length();
      if (b - a > minArc && !clear(pl.at(a), pl.at(b))) {
        double mid = 0.5 * (a + b);
        if (pl.closed && mid >= pl.length()) mid -= pl.length();
        out.push_back(mid);
        changed = true;
      }
    }
    if (pl.closed) std::sort(out.begin(), out.end());
    params = std::move(out);
    if (!changed) break;
  }
  return params;
}

// Marching squares of f > 0 on a sample grid; every line comes back closed (the caller pads f with
// negative samples).
std::vector<Polyline> traceIsoLines(const std::vector<double>& f, int sw, int sh,
                                    const std::function<glm::dvec2(double, double)>& samplePos) {
  struct Seg {
    std::int64_t e0, e1;
  };
  std::vector<Seg> segs;
  auto val = [&](int i, int j) { return f[static_cast<std::size_t>(j) * sw + i]; };
  auto hEdge = [&](int i, int j) { return 2 * (static_cast<std::int64_t>(j) * sw + i); };
  auto vEdge = [&](int i, int j) { return 2 * (static_cast<std::int64_t>(j) * sw + i) + 1; };
  for (int j = 0; j + 1 < sh; ++j)
    for (int i = 0; i + 1 < sw; ++i) {
      const bool bl = val(i, j) > 0, br = val(i + 1, j) > 0, tr = val(i + 1, j + 1) > 0, tl = val(i, j + 1) > 0;
      const int c = (bl ? 1 : 0) | (br ? 2 : 0) | (tr ? 4 : 0) | (tl ? 8 : 0);
      if (c == 0 || c == 15) continue;
      const std::int64_t e0 = hEdge(i, j), e1 = vEdge(i + 1, j), e2 = hEdge(i, j + 1), e3 = vEdge(i, j);
      if (c == 5 || c == 10) {
        const double centre = 0.25 * (val(i, j) + val(i + 1, j) + val(i + 1, j + 1) + val(i, j + 1));
        const bool inside = centre > 0;
        if ((c == 5) == inside) {  // cut off br and tl
          segs.push_back({e0, e1});
          segs.push_back({e2, e3});
        } else {  // cut off bl and tr
          segs.push_back({e0, e3});
          segs.push_back({e1, e2});
        }
        continue;
      }
      std::int64_t ends[2];
      int k = 0;
      if (bl != br) ends[k++] = e0;
      if (br != tr) ends[k++] = e1;
      if (tr != tl) ends[k++] = e2;
      if (tl != bl) ends[k++] = e3;
      BSVR_ASSERT(k == 2, "traceIsoLines(): marching squares case without two crossings");
      segs.push_back({ends[0], ends[1]});
    }
  std::unordered_map<std::int64_t, std::array<int, 2>> byEdge;
  byEdge.reserve(segs.size() * 2);
  for (int s = 0; s < static_cast<int>(segs.size()); ++s)
    for (std::int64_t e : {segs[s].e0, segs[s].e1}) {
      auto [it, fresh] = byEdge.try_emplace(e, std::array<int, 2>{s, -1});
      if (!fresh) it->second[1] = s;
    }
  auto crossing = [&](std::int64_t e) {
    const std::int64_t cell = e / 2;
    const int i = static_cast<int>(cell % sw), j = static_cast<int>(cell / sw);
    const int i2 = (e % 2 == 0) ? i + 1 : i, j2 = (e % 2 == 0) ? j : j + 1;
    const double a = val(i, j), b = val(i2, j2);
    const double t = (a != b) ? a / (a - b) : 0.5;
    return samplePos(i + t * (i2 - i), j + t * (j2 - j));
  };
  std::vector<char> used(segs.size(), 0);
  std::vector<Polyline> lines;
  for (int s0 = 0; s0 < static_cast<int>(segs.size()); ++s0) {
    if (used[s0]) continue;
    Polyline pl;
    pl.closed = true;
    int s = s0;
    std::int64_t e = segs[s0].e0;
    while (s >= 0 && !used[s]) {
      used[s] = 1;
      pl.p.push_back(crossing(e));
      e = (segs[s].e0 == e) ? segs[s].e1 : segs[s].e0;
      const auto& pair = byEdge[e];
      s = (pair[0] == s) ? pair[1] : pair[0];
    }
    pl.finish();
    lines.push_back(std::move(pl));
  }
  return lines;
}

struct EdgeSet {
  std::set<std::pair<int, int>> pairs;
  bool has(int a, int b) const { return pairs.count({std::min(a, b), std::max(a, b)}) > 0; }
  bool add(int a, int b) { return a != b && pairs.insert({std::min(a, b), std::max(a, b)}).second; }
};

}  // namespace

core::Result<RouteGraph> buildRouteGraph(const core::OccupancyGrid& grid, const RouteOptions& o,
                                         core::Progress& progress) {
  const char* fn = "mapping::buildRouteGraph()";
  if (grid.empty()) return core::fail("{}: the grid is empty", fn);
  if (!(o.robotRadius >= 0) || !(o.wallDistance > o.robotRadius))
    return core::fail("{}: options: wallDistance {} m must exceed robotRadius {} m (>= 0)", fn, o.wallDistance,
                      o.robotRadius);
  if (!(o.nodeSpacing > 0) || !(o.reachableDistance > 0))
    return core::fail("{}: options: nodeSpacing {} m and reachableDistance {} m must be positive", fn, o.nodeSpacing,
                      o.reachableDistance);
  const GridFrame f(grid);
  const int W = f.w, H = f.h;
  const double res = f.res;
  const auto st = detail::cellStates(grid);
  const std::size_t freeCount = static_cast<std::size_t>(std::count(st.begin(), st.end(), detail::kFree));
  if (freeCount == 0)
    return core::fail("{}: the grid ({} x {} cells) has no free cell: nothing to route", fn, W, H);

  progress.begin("route graph", 6);
  RouteGraph g;
  g.options = o;
  g.width = W;
  g.height = H;

  // 1. Obstacle and wall points: cells bordering free space (the nearest obstacle of a free cell is
  // always one of them), and the outside of the grid next to free border cells.
  std::vector<glm::dvec2> obstaclePts, wallPts;
  for (int y = -1; y <= H; ++y)
    for (int x = -1; x <= W; ++x) {
      const bool inside = x >= 0 && y >= 0 && x < W && y < H;
      const std::uint8_t s = inside ? st[f.index(x, y)] : static_cast<std::uint8_t>(detail::kUnknown);
      if (s == detail::kFree) continue;
      bool border = false;
      for (int k = 0; k < 8 && !border; ++k) {
        const int nx = x + kDx[k], ny = y + kDy[k];
        border = nx >= 0 && ny >= 0 && nx < W && ny < H && st[f.index(nx, ny)] == detail::kFree;
      }
      if (!border) continue;
      obstaclePts.push_back(f.centre(x, y));
      if (o.unknownIsWall || s == detail::kOccupied || !inside) wallPts.push_back(f.centre(x, y));
    }
  if (wallPts.empty()) wallPts = obstaclePts;  // BSVR_ASSERT-free: obstaclePts holds the grid border at least

  // 2. Distances (k-d tree, one query per free cell). Distances are to the near face of the cell.
  const KdTree2 obstacleTree(obstaclePts);
  std::unique_ptr<KdTree2> wallTreeOwn;
  if (!o.unknownIsWall) wallTreeOwn = std::make_unique<KdTree2>(wallPts);
  const KdTree2& wallTree = o.unknownIsWall ? obstacleTree : *wallTreeOwn;
  std::vector<float> clearance(grid.cellCount(), -1.0f);
  g.wallDistance.assign(grid.cellCount(), -1.0f);
  std::vector<std::int32_t> nearestWall(grid.cellCount(), -1);
  for (int y = 0; y < H; ++y) {
    if (progress.cancelled()) return core::fail("{}: cancelled", fn);
    for (int x = 0; x < W; ++x) {
      const std::size_t i = f.index(x, y);
      if (st[i] != detail::kFree) continue;
      const glm::dvec2 c = f.centre(x, y);
      const auto [oi, od2] = obstacleTree.nearest(c);
      clearance[i] = static_cast<float>(std::max(0.0, std::sqrt(od2) - 0.5 * res));
      if (o.unknownIsWall) {
        g.wallDistance[i] = clearance[i];
        nearestWall[i] = static_cast<std::int32_t>(oi);
      } else {
        const auto [wi, wd2] = wallTree.nearest(c);
        g.wallDistance[i] = static_cast<float>(std::max(0.0, std::sqrt(wd2) - 0.5 * res));
        nearestWall[i] = static_cast<std::int32_t>(wi);
      }
    }
  }
  progress.step();

  // 3. Traversable islands (8-connected).
  g.islandOfCell.assign(grid.cellCount(), -1);
  std::vector<RouteIsland> islands;
  {
    std::vector<int> stack;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i0 = f.index(x, y);
        if (clearance[i0] < o.robotRadius || g.islandOfCell[i0] >= 0) continue;
        RouteIsland isl;
        isl.id = static_cast<int>(islands.size());
        glm::dvec2 lo(1e300), hi(-1e300);
        g.islandOfCell[i0] = isl.id;
        stack.assign(1, static_cast<int>(i0));
        while (!stack.empty()) {
          const int ci = stack.back();
          stack.pop_back();
          const int cx = ci % W, cy = ci / W;
          ++isl.cellCount;
          const glm::dvec2 c = f.toWorld(f.centre(cx, cy));
          lo = glm::min(lo, c);
          hi = glm::max(hi, c);
          for (int k = 0; k < 8; ++k) {
            const int nx = cx + kDx[k], ny = cy + kDy[k];
            if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
            const std::size_t ni = f.index(nx, ny);
            if (g.islandOfCell[ni] >= 0 || clearance[ni] < o.robotRadius) continue;
            g.islandOfCell[ni] = isl.id;
            stack.push_back(static_cast<int>(ni));
          }
        }
        isl.area = static_cast<double>(isl.cellCount) * res * res;
        isl.min = lo;
        isl.max = hi;
        islands.push_back(isl);
      }
    if (islands.empty())
      return core::fail("{}: no traversable cell: all {} free cells are closer than the robot radius {} m to a wall "
                        "or unknown space",
                        fn, freeCount, o.robotRadius);
    // Largest first; renumber.
    std::vector<int> order(islands.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return islands[a].cellCount > islands[b].cellCount; });
    std::vector<int> newId(islands.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
      newId[order[k]] = static_cast<int>(k);
      g.islands.push_back(islands[order[k]]);
      g.islands.back().id = static_cast<int>(k);
    }
    for (auto& v : g.islandOfCell)
      if (v >= 0) v = newId[v];
  }
  progress.step();
  auto traversable = [&](int x, int y) { return g.islandOfCell[f.index(x, y)] >= 0; };
  auto clear = [&](const glm::dvec2& a, const glm::dvec2& b) { return detail::segmentCells(f, a, b, traversable); };
  auto cellTraversable = [&](const glm::dvec2& p) {
    int x = 0, y = 0;
    return f.cellOf(p, x, y) && traversable(x, y);
  };

  // 4. A lines: iso-lines of wallDistance on the cell-centre samples, padded with obstacles.
  const int sw = W + 2, sh = H + 2;
  std::vector<double> field(static_cast<std::size_t>(sw) * sh, -o.wallDistance);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float d = g.wallDistance[f.index(x, y)];
      if (d >= 0) field[static_cast<std::size_t>(y + 1) * sw + (x + 1)] = d - o.wallDistance;
    }
  std::vector<Polyline> loops =
      traceIsoLines(field, sw, sh, [&](double si, double sj) { return glm::dvec2((si - 0.5) * res, (sj - 0.5) * res); });
  loops.erase(std::remove_if(loops.begin(), loops.end(),
                             [&](const Polyline& pl) { return pl.p.size() < 3 || pl.length() < 2 * res; }),
              loops.end());
  progress.step();
  if (progress.cancelled()) return core::fail("{}: cancelled", fn);

  // 5. B lines: the discrete medial axis where the wall is nearer than wallDistance, thinned.
  const double tol = o.centreTolerance > 0 ? o.centreTolerance : 1.05 * res;  // one cell, with float slack
  const double cosMax = std::cos(o.centreMinAngleDeg * M_PI / 180.0);
  cv::Mat ridge(H, W, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = f.index(x, y);
      if (!traversable(x, y) || g.wallDistance[i] >= o.wallDistance) continue;
      const glm::dvec2 c = f.centre(x, y);
      const glm::dvec2 v1 = wallTree.point(static_cast<std::size_t>(nearestWall[i])) - c;
      const double d1 = glm::length(v1);
      for (int k = 0; k < 8; ++k) {
        const int nx = x + kDx[k], ny = y + kDy[k];
        if (nx < 0 || ny < 0 || nx >= W || ny >= H) continue;
        const std::int32_t nw = nearestWall[f.index(nx, ny)];
        if (nw < 0 || nw == nearestWall[i]) continue;
        const glm::dvec2 v2 = wallTree.point(static_cast<std::size_t>(nw)) - c;
        const double d2 = glm::length(v2);
        if (d2 - d1 > tol || d1 <= 0 || d2 <= 0) continue;
        if (glm::dot(v1, v2) / (d1 * d2) <= cosMax) {
          ridge.at<std::uint8_t>(y, x) = 255;
          break;
        }
      }
    }
  cv::Mat skel;
  cv::ximgproc::thinning(ridge, skel, cv::ximgproc::THINNING_ZHANGSUEN);
  auto isSkel = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < W && y < H && skel.at<std::uint8_t>(y, x) != 0;
  };
  std::vector<std::uint8_t> deg(grid.cellCount(), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      if (isSkel(x, y))
        for (int k = 0; k < 8; ++k) deg[f.index(x, y)] += isSkel(x + kDx[k], y + kDy[k]) ? 1 : 0;
  struct Branch {
    std::vector<int> pix;  // cell indices, first and last are end/junction pixels
  };
  std::vector<Branch> branches;
  {
    std::vector<char> visited(grid.cellCount(), 0);
    auto neighboursOf = [&](int pi, std::vector<int>& out) {
      out.clear();
      const int x = pi % W, y = pi / W;
      for (int k = 0; k < 8; ++k)
        if (isSkel(x + kDx[k], y + kDy[k])) out.push_back(static_cast<int>(f.index(x + kDx[k], y + kDy[k])));
    };
    std::vector<int> nbs, nbs2;
    auto walk = [&](int start, int first) {
      Branch b;
      b.pix.push_back(start);
      int prev = start, cur = first;
      while (true) {
        b.pix.push_back(cur);
        if (deg[cur] != 2 || cur == start) break;
        visited[cur] = 1;
        neighboursOf(cur, nbs2);
        int next = -1;
        for (int q : nbs2)
          if (q != prev && (deg[q] != 2 || !visited[q] || q == start)) next = q;
        if (next < 0) break;
        prev = cur;
        cur = next;
      }
      return b;
    };
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int p = static_cast<int>(f.index(x, y));
        if (!isSkel(x, y) || deg[p] == 2) continue;
        neighboursOf(p, nbs);
        for (int q : nbs) {
          if (deg[q] != 2) {
            if (p < q) branches.push_back({{p, q}});
            continue;
          }
          if (visited[q]) continue;
          branches.push_back(walk(p, q));
        }
      }
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int p = static_cast<int>(f.index(x, y));
        if (!isSkel(x, y) || deg[p] != 2 || visited[p]) continue;
        visited[p] = 1;
        neighboursOf(p, nbs);
        branches.push_back(walk(p, nbs.front()));  // a closed centre line: ends where it began
      }
  }
  auto pixPos = [&](int pi) { return f.centre(pi % W, pi / W); };
  auto branchLine = [&](const Branch& b) {
    Polyline pl;
    for (int pi : b.pix) pl.p.push_back(pixPos(pi));
    pl.finish();
    return pl;
  };
  branches.erase(std::remove_if(branches.begin(), branches.end(),
                                [&](const Branch& b) {
                                  const bool freeEnd = deg[b.pix.front()] <= 1 || deg[b.pix.back()] <= 1;
                                  return freeEnd && branchLine(b).length() < o.minCentreLineLength;
                                }),
                 branches.end());
  progress.step();

  // 6. C nodes: a free end of a centre line joins the nearest A-line point (clear, within reach).
  struct CPoint {
    int loop;
    double s;
    int node = -1;
  };
  std::vector<CPoint> cPoints;
  std::map<int, int> endToC;  // end pixel -> index in cPoints
  if (!loops.empty()) {
    std::vector<glm::dvec2> verts;
    std::vector<std::pair<int, double>> vertRef;
    for (int l = 0; l < static_cast<int>(loops.size()); ++l)
      for (std::size_t k = 0; k < loops[l].p.size(); ++k) {
        verts.push_back(loops[l].p[k]);
        vertRef.emplace_back(l, loops[l].s[k]);
      }
    const KdTree2 vtree(verts);
    for (const Branch& b : branches)
      for (int endPix : {b.pix.front(), b.pix.back()}) {
        if (deg[endPix] != 1 || endToC.count(endPix)) continue;
        const glm::dvec2 e = pixPos(endPix);
        const auto [vi, d2] = vtree.nearest(e);
        if (std::sqrt(d2) > o.wallDistance + o.nodeSpacing || !clear(e, verts[vi])) continue;
        const auto [loop, s] = vertRef[vi];
        int found = -1;
        for (int k = 0; k < static_cast<int>(cPoints.size()); ++k) {
          if (cPoints[k].loop != loop) continue;
          const double L = loops[loop].length();
          double ds = std::abs(cPoints[k].s - s);
          ds = std::min(ds, L - ds);
          if (ds < 0.5 * o.nodeSpacing) found = k;
        }
        if (found < 0) {
          found = static_cast<int>(cPoints.size());
          cPoints.push_back({loop, s});
        }
        endToC[endPix] = found;
      }
  }

  // 7. Nodes and adjacent edges.
  EdgeSet adjacent;
  auto addNode = [&](RouteNodeType type, const glm::dvec2& gp, int line) {
    RouteNode n;
    n.id = static_cast<int>(g.nodes.size());
    n.type = type;
    n.position = f.toWorld(gp);
    n.line = line;
    int x = 0, y = 0;
    f.cellOf(gp, x, y);
    n.island = g.islandOfCell[f.index(x, y)];
    n.wallDistance = g.wallDistance[f.index(x, y)];
    g.nodes.push_back(n);
    return n.id;
  };
  auto addAdjacent = [&](int a, int b) {
    if (a < 0 || b < 0 || a == b) return;
    const glm::dvec2 pa = f.toGrid(g.nodes[a].position), pb = f.toGrid(g.nodes[b].position);
    if (!clear(pa, pb)) return;  // not drivable: the line is broken here
    adjacent.add(a, b);
  };
  for (int l = 0; l < static_cast<int>(loops.size()); ++l) {
    const Polyline& pl = loops[l];
    const double L = pl.length();
    std::vector<std::pair<double, int>> fixed;  // (s, cPoint)
    for (int k = 0; k < static_cast<int>(cPoints.size()); ++k)
      if (cPoints[k].loop == l) fixed.emplace_back(cPoints[k].s, k);
    std::sort(fixed.begin(), fixed.end());
    std::vector<double> params;
    std::map<double, int> fixedAt;
    if (fixed.empty()) {
      const int n = std::max(1, static_cast<int>(std::lround(L / o.nodeSpacing)));
      for (int k = 0; k < n; ++k) params.push_back(L * k / n);
    } else {
      for (std::size_t k = 0; k < fixed.size(); ++k) {
        const double a = fixed[k].first;
        double b = fixed[(k + 1) % fixed.size()].first;
        if (k + 1 == fixed.size()) b += L;
        const int n = std::max(1, static_cast<int>(std::lround((b - a) / o.nodeSpacing)));
        fixedAt[a] = fixed[k].second;
        params.push_back(a);
        for (int m = 1; m < n; ++m) params.push_back(std::fmod(a + (b - a) * m / n, L));
      }
      std::sort(params.begin(), params.end());
    }
    params = subdivide(pl, params, 2 * res, clear);
    std::vector<int> ids;
    for (double s : params) {
      const glm::dvec2 p = pl.at(s);
      if (!cellTraversable(p)) {
        ids.push_back(-1);
        continue;
      }
      const auto it = fixedAt.find(s);
      if (it != fixedAt.end()) {
        const int id = addNode(RouteNodeType::C, p, l);
        cPoints[it->second].node = id;
        ids.push_back(id);
      } else {
        ids.push_back(addNode(RouteNodeType::A, p, l));
      }
    }
    for (std::size_t k = 0; k + 1 < ids.size(); ++k) addAdjacent(ids[k], ids[k + 1]);
    if (ids.size() >= 3) addAdjacent(ids.back(), ids.front());
  }
  {
    std::unordered_map<int, int> endNode;  // skeleton end/junction pixel -> node
    auto endpoint = [&](int pix) {
      const int x = pix % W, y = pix / W;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (x + dx < 0 || y + dy < 0 || x + dx >= W || y + dy >= H) continue;
          const auto it = endNode.find(static_cast<int>(f.index(x + dx, y + dy)));
          if (it != endNode.end()) return it->second;
        }
      const int id = addNode(RouteNodeType::B, pixPos(pix), -1);
      endNode[pix] = id;
      return id;
    };
    int lineId = 0;
    for (const Branch& b : branches) {
      const Polyline pl = branchLine(b);
      const double L = pl.length();
      const int a = endpoint(b.pix.front()), z = endpoint(b.pix.back());
      if (a == z && L < 2 * res) continue;
      const int line = lineId++;
      if (g.nodes[a].line < 0) g.nodes[a].line = line;
      if (g.nodes[z].line < 0) g.nodes[z].line = line;
      const int n = std::max(1, static_cast<int>(std::lround(L / o.nodeSpacing)));
      std::vector<double> params;
      for (int k = 0; k <= n; ++k) params.push_back(L * k / n);
      params = subdivide(pl, params, 2 * res, clear);
      std::vector<int> ids;
      for (std::size_t k = 0; k < params.size(); ++k) {
        if (k == 0) ids.push_back(a);
        else if (k + 1 == params.size()) ids.push_back(z);
        else ids.push_back(cellTraversable(pl.at(params[k])) ? addNode(RouteNodeType::B, pl.at(params[k]), line) : -1);
      }
      for (std::size_t k = 0; k + 1 < ids.size(); ++k) addAdjacent(ids[k], ids[k + 1]);
      for (int endPix : {b.pix.front(), b.pix.back()}) {
        const auto it = endToC.find(endPix);
        if (it != endToC.end()) addAdjacent(endPix == b.pix.front() ? a : z, cPoints[it->second].node);
      }
    }
  }
  progress.step();
  if (progress.cancelled()) return core::fail("{}: cancelled", fn);

  // 8. Reachable edges: other nodes within reachableDistance with a clear straight segment.
  for (const auto& [a, b] : adjacent.pairs)
    g.edges.push_back({a, b, RouteEdgeType::Adjacent, glm::length(g.nodes[a].position - g.nodes[b].position)});
  if (!g.nodes.empty()) {
    std::vector<glm::dvec2> pos;
    for (const auto& n : g.nodes) pos.push_back(f.toGrid(n.position));
    const KdTree2 ntree(pos);
    std::vector<std::pair<std::uint32_t, double>> hits;
    for (const auto& n : g.nodes) {
      ntree.within(pos[n.id], o.reachableDistance, hits);
      std::sort(hits.begin(), hits.end());
      for (const auto& [j, d2] : hits) {
        const int m = static_cast<int>(j);
        if (m <= n.id || adjacent.has(n.id, m) || g.nodes[m].island != n.island) continue;
        if (clear(pos[n.id], pos[m])) g.edges.push_back({n.id, m, RouteEdgeType::Reachable, std::sqrt(d2)});
      }
    }
  }
  for (const auto& n : g.nodes)
    if (n.island >= 0) ++g.islands[n.island].nodeCount;
  progress.step();
  progress.end();
  return g;
}

}  // namespace bsvr::mapping
