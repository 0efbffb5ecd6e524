#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>

#include "TestSupport.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/mapping/route/Coverage.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteGraph.h"
#include "bsvr/mapping/route/RouteImage.h"
#include "bsvr/mapping/route/RouteJson.h"

using namespace bsvr;
using mapping::RouteEdgeType;
using mapping::RouteNodeType;

namespace {

constexpr double kRes = 0.05;

struct Rect {
  double x0, y0, x1, y1;
};

// Unknown everywhere, the rectangles free, and two cells of wall around the free space.
core::OccupancyGrid makeGrid(double w, double h, const std::vector<Rect>& freeRects) {
  const int W = static_cast<int>(std::lround(w / kRes)), H = static_cast<int>(std::lround(h / kRes));
  core::OccupancyGrid g(W, H, kRes);
  std::vector<char> isFree(static_cast<std::size_t>(W) * H, 0);
  for (const auto& r : freeRects)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const double cx = (x + 0.5) * kRes, cy = (y + 0.5) * kRes;
        if (cx > r.x0 && cx < r.x1 && cy > r.y0 && cy < r.y1) isFree[g.index(x, y)] = 1;
      }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (isFree[g.index(x, y)]) {
        g.setProbability(x, y, 0.02);
        continue;
      }
      bool nearFree = false;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx)
          if (g.contains(x + dx, y + dy) && isFree[g.index(x + dx, y + dy)]) nearFree = true;
      if (nearFree) g.setProbability(x, y, 0.98);
    }
  return g;
}

// Distance from p to the nearest occupied cell's face (brute force), as the graph defines it.
double wallDistanceBrute(const core::OccupancyGrid& g, const glm::dvec2& p) {
  double best = 1e9;
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x)
      if (g.state(x, y) != core::CellState::Free) best = std::min(best, glm::length(g.cellCentre(x, y) - p));
  return best - 0.5 * kRes;
}

struct Planned {
  mapping::RouteGraph graph;
  mapping::Route route;
  mapping::CoverageResult coverage;
};

Planned plan(const core::OccupancyGrid& g, const glm::dvec2& start, const mapping::RouteOptions& o = {}) {
  core::SilentProgress progress;
  auto graph = mapping::buildRouteGraph(g, o, progress);
  EXPECT_TRUE(graph.ok()) << graph.message();
  if (!graph.ok()) return {};
  auto route = mapping::planRoute(*graph, g, start, o);
  EXPECT_TRUE(route.ok()) << route.message();
  if (!route.ok()) return {};
  Planned p{std::move(graph).value(), std::move(route).value(), {}};
  p.coverage = mapping::computeCoverage(g, p.route, o);
  std::printf("%s: A %zu B %zu C %zu, route %.1f m, coverage %.2f %% (%zu/%zu)\n",
              ::testing::UnitTest::GetInstance()->current_test_info()->name(), p.graph.count(RouteNodeType::A),
              p.graph.count(RouteNodeType::B), p.graph.count(RouteNodeType::C), p.route.length, 100 * p.coverage.ratio,
              p.coverage.seen, p.coverage.total);
  return p;
}

// The properties every route must have.
void checkRoute(const core::OccupancyGrid& g, const Planned& p, const mapping::RouteOptions& o = {}) {
  const auto& r = p.route;
  ASSERT_GE(r.nodes.size(), 3u);
  ASSERT_EQ(r.nodes.size(), r.positions.size());
  // Every hop straight and obstacle-free with the robot's clearance.
  for (std::size_t k = 0; k + 1 < r.positions.size(); ++k)
    EXPECT_TRUE(mapping::segmentClear(p.graph, g, r.positions[k], r.positions[k + 1]))
        << "hop " << k << " (" << r.positions[k].x << ", " << r.positions[k].y << ") -> (" << r.positions[k + 1].x
        << ", " << r.positions[k + 1].y << ")";
  // Step 7: the second half is the first reversed.
  ASSERT_EQ(r.nodes.size(), 2 * r.reverseFrom + 1);
  for (std::size_t k = 0; k <= r.reverseFrom; ++k) EXPECT_EQ(r.nodes[r.reverseFrom + k], r.nodes[r.reverseFrom - k]);
  // Every node of the island visited (or passed by within reach by Step 3's smoothing).
  EXPECT_TRUE(r.unvisited.empty()) << r.unvisited.size() << " nodes not visited";
  std::vector<char> on(p.graph.nodes.size(), 0);
  for (int id : r.nodes)
    if (id >= 0) on[id] = 1;
  for (int id : r.passedBy) {
    EXPECT_FALSE(on[id]) << "node " << id << " both dropped and visited";
    double best = 1e9;
    for (const auto& q : r.positions) best = std::min(best, glm::length(q - p.graph.nodes[id].position));
    EXPECT_LE(best, o.reachableDistance);
  }
  for (const auto& n : p.graph.nodes)
    if (n.island == r.island)
      EXPECT_TRUE(on[n.id] || std::count(r.passedBy.begin(), r.passedBy.end(), n.id)) << "node " << n.id;
  double len = 0;
  for (std::size_t k = 0; k + 1 < r.positions.size(); ++k) len += glm::length(r.positions[k + 1] - r.positions[k]);
  EXPECT_NEAR(r.length, len, 1e-6);
  // A nodes at wallDistance from the nearest wall (one cell), spaced at nodeSpacing.
  for (const auto& n : p.graph.nodes)
    if (n.type == RouteNodeType::A) EXPECT_NEAR(wallDistanceBrute(g, n.position), o.wallDistance, kRes) << n.id;
  std::vector<double> gaps;
  for (const auto& e : p.graph.edges)
    if (e.type == RouteEdgeType::Adjacent && p.graph.nodes[e.a].type == RouteNodeType::A &&
        p.graph.nodes[e.b].type == RouteNodeType::A)
      gaps.push_back(e.length);
  ASSERT_FALSE(gaps.empty());
  std::sort(gaps.begin(), gaps.end());
  EXPECT_NEAR(gaps[gaps.size() / 2], o.nodeSpacing, 0.15);
  EXPECT_LE(gaps.back(), 1.5 * o.nodeSpacing);
}

std::map<RouteNodeType, std::size_t> counts(const mapping::RouteGraph& g) {
  return {{RouteNodeType::A, g.count(RouteNodeType::A)},
          {RouteNodeType::B, g.count(RouteNodeType::B)},
          {RouteNodeType::C, g.count(RouteNodeType::C)}};
}

void writePicture(const core::OccupancyGrid& g, const Planned& p, const std::string& name, int scale,
                  std::filesystem::path dir = {}) {
  if (dir.empty()) dir = test::scratchDir();
  const auto img = mapping::drawRoute(g, p.graph, p.route, scale);
  ASSERT_EQ(img.width, g.width() * scale);
  ASSERT_EQ(img.height, g.height() * scale);
  const auto s = io::writePng(img, dir / (name + ".png"));
  EXPECT_TRUE(s.ok()) << s.message();
}

}  // namespace

TEST(RouteGraph, CorridorHasTwoALinesAlongTheWallsAndFullCoverage) {
  const auto g = makeGrid(11, 3, {{0.5, 0.5, 10.5, 2.5}});  // 10 m x 2 m
  const auto p = plan(g, {1.0, 1.5});
  checkRoute(g, p);
  // One A loop 0.6 m inside the walls: 8.8 m x 0.8 m around, ~19 m long, ~19 nodes.
  EXPECT_NEAR(static_cast<double>(p.graph.count(RouteNodeType::A)), 19.0, 2.0);
  EXPECT_EQ(p.graph.count(RouteNodeType::B), 0u);
  EXPECT_GT(p.graph.count(RouteEdgeType::Reachable), 0u);
  EXPECT_EQ(p.graph.islands.size(), 1u);
  EXPECT_NEAR(p.graph.islands[0].area, (10 - 0.4) * (2 - 0.4), 0.5);
  EXPECT_GE(p.coverage.ratio, 0.95) << p.coverage.seen << "/" << p.coverage.total;
  writePicture(g, p, "corridor", 4);
}

TEST(RouteGraph, NarrowPassageGetsBNodesOnItsCentreLineJoinedByC) {
  // Room 6 x 5, a 0.8 m x 2 m passage, room 4 x 5.
  const auto g = makeGrid(13, 6, {{0.5, 0.5, 6.5, 5.5}, {6.4, 2.6, 8.6, 3.4}, {8.5, 0.5, 12.5, 5.5}});
  const auto p = plan(g, {1.5, 1.5});
  checkRoute(g, p);
  const auto c = counts(p.graph);
  EXPECT_GE(c.at(RouteNodeType::C), 2u);
  int inPassage = 0;
  for (const auto& n : p.graph.nodes)
    if (n.type == RouteNodeType::B && n.position.x > 6.2 && n.position.x < 8.8) {
      ++inPassage;
      EXPECT_NEAR(n.position.y, 3.0, kRes + 1e-9) << "B node " << n.id << " off the centre line";
    }
  EXPECT_GE(inPassage, 2);
  // The route enters the passage from a C node into B nodes.
  bool entered = false;
  for (std::size_t k = 0; k + 1 < p.route.nodes.size(); ++k) {
    const int a = p.route.nodes[k], b = p.route.nodes[k + 1];
    if (a >= 0 && b >= 0 && p.graph.nodes[a].type == RouteNodeType::C && p.graph.nodes[b].type == RouteNodeType::B)
      entered = true;
  }
  EXPECT_TRUE(entered);
  // Both rooms are reached: route nodes in the second room.
  EXPECT_TRUE(std::any_of(p.route.positions.begin(), p.route.positions.end(), [](const glm::dvec2& q) { return q.x > 9; }));
  EXPECT_GE(p.coverage.ratio, 0.95) << p.coverage.seen << "/" << p.coverage.total;
  writePicture(g, p, "narrow", 4);
}

TEST(RouteGraph, TwoRoomsJoinedByADoor) {
  // Wall of 0.1 m at x = 5.5..5.6 with a 0.9 m door.
  const auto g = makeGrid(11.1, 6, {{0.5, 0.5, 5.45, 5.5}, {5.4, 2.5, 5.7, 3.4}, {5.65, 0.5, 10.6, 5.5}});
  const auto p = plan(g, {1.5, 1.5});
  checkRoute(g, p);
  EXPECT_GE(p.graph.count(RouteNodeType::C), 2u);
  EXPECT_GE(p.graph.count(RouteNodeType::B), 1u);
  EXPECT_TRUE(std::any_of(p.route.positions.begin(), p.route.positions.end(), [](const glm::dvec2& q) { return q.x > 7; }));
  EXPECT_GE(p.coverage.ratio, 0.95) << p.coverage.seen << "/" << p.coverage.total;
  writePicture(g, p, "door", 4);
}

TEST(RouteGraph, JsonRoundTrip) {
  const auto g = makeGrid(13, 6, {{0.5, 0.5, 6.5, 5.5}, {6.4, 2.6, 8.6, 3.4}, {8.5, 0.5, 12.5, 5.5}});
  const auto p = plan(g, {1.5, 1.5});
  const auto dir = test::scratchDir();
  const auto path = dir / "route.json";
  ASSERT_TRUE(mapping::writeRouteJson(p.graph, p.route, path).ok());
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  auto back = mapping::readRouteJson(path);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->graph.nodes.size(), p.graph.nodes.size());
  for (std::size_t k = 0; k < p.graph.nodes.size(); ++k) {
    EXPECT_EQ(back->graph.nodes[k].type, p.graph.nodes[k].type);
    EXPECT_NEAR(glm::length(back->graph.nodes[k].position - p.graph.nodes[k].position), 0.0, 1e-9);
  }
  ASSERT_EQ(back->graph.edges.size(), p.graph.edges.size());
  for (std::size_t k = 0; k < p.graph.edges.size(); ++k) {
    EXPECT_EQ(back->graph.edges[k].a, p.graph.edges[k].a);
    EXPECT_EQ(back->graph.edges[k].type, p.graph.edges[k].type);
  }
  EXPECT_EQ(back->route.nodes, p.route.nodes);
  EXPECT_EQ(back->route.reverseFrom, p.route.reverseFrom);
  EXPECT_NEAR(back->route.length, p.route.length, 1e-9);
  EXPECT_EQ(back->graph.islands.size(), p.graph.islands.size());
  // The documented layout.
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("version"), 1);
  EXPECT_EQ(j.at("nodes")[0].at("type").get<std::string>().size(), 1u);
  EXPECT_TRUE(j.at("edges")[0].at("type") == "adjacent" || j.at("edges")[0].at("type") == "reachable");
  // Corrupt files: one clear message each.
  {
    std::ofstream(dir / "bad.json") << R"({"version":1,"nodes":[{"id":0,"type":"Q","position":[0,0]}],"edges":[],"route":[],"reverse_from":0,"length_m":0})";
    auto bad = mapping::readRouteJson(dir / "bad.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("nodes[0]"), std::string::npos) << bad.message();
    EXPECT_NE(bad.message().find("'Q'"), std::string::npos) << bad.message();
  }
  {
    std::ofstream(dir / "bad2.json") << "{\"version\":1,";
    auto bad = mapping::readRouteJson(dir / "bad2.json");
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("not JSON"), std::string::npos) << bad.message();
  }
}

TEST(RouteBadInput, NoFreeCell) {
  core::OccupancyGrid g(40, 30, kRes);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) g.setProbability(x, y, 0.9);
  core::SilentProgress progress;
  auto r = mapping::buildRouteGraph(g, {}, progress);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("no free cell"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("buildRouteGraph"), std::string::npos) << r.message();
  auto empty = mapping::buildRouteGraph(core::OccupancyGrid{}, {}, progress);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.message().find("empty"), std::string::npos);
  // Free cells, but all too close to a wall for the robot.
  const auto narrow = makeGrid(3, 3, {{0.5, 0.5, 2.5, 0.8}});
  auto n = mapping::buildRouteGraph(narrow, {}, progress);
  ASSERT_FALSE(n.ok());
  EXPECT_NE(n.message().find("no traversable cell"), std::string::npos) << n.message();
}

TEST(RouteBadInput, StartInsideAWallOrUnknown) {
  const auto g = makeGrid(11, 3, {{0.5, 0.5, 10.5, 2.5}});
  core::SilentProgress progress;
  auto graph = mapping::buildRouteGraph(g, {}, progress);
  ASSERT_TRUE(graph.ok());
  auto r = mapping::planRoute(*graph, g, glm::dvec2(0.45, 1.5), {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("inside a wall"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("(0.45, 1.50)"), std::string::npos) << r.message();
  auto u = mapping::planRoute(*graph, g, glm::dvec2(0.1, 0.1), {});
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.message().find("unknown space"), std::string::npos) << u.message();
  auto out = mapping::planRoute(*graph, g, glm::dvec2(-3, 1), {});
  ASSERT_FALSE(out.ok());
  EXPECT_NE(out.message().find("outside the grid"), std::string::npos) << out.message();
  auto close = mapping::planRoute(*graph, g, glm::dvec2(0.55, 1.5), {});
  ASSERT_FALSE(close.ok());
  EXPECT_NE(close.message().find("robot radius"), std::string::npos) << close.message();
}

TEST(RouteBadInput, DisconnectedIslandsReportedAndTheStartOneRouted) {
  // Two rooms without a door, and a small closet.
  const auto g = makeGrid(16, 6, {{0.5, 0.5, 6.5, 5.5}, {6.8, 0.5, 12.5, 5.5}, {12.8, 0.5, 15.5, 2.5}});
  const auto p = plan(g, {10.0, 3.0});
  ASSERT_EQ(p.graph.islands.size(), 3u);
  EXPECT_NEAR(p.graph.islands[0].area, 5.6 * 4.6, 0.3);
  EXPECT_NEAR(p.graph.islands[1].area, 5.3 * 4.6, 0.3);
  EXPECT_NEAR(p.graph.islands[2].area, 2.3 * 1.6, 0.3);
  EXPECT_GT(p.graph.islands[2].min.x, 12.8);
  for (const auto& isl : p.graph.islands) EXPECT_GT(isl.nodeCount, 0);
  checkRoute(g, p);
  EXPECT_EQ(p.route.island, 1);
  for (const auto& q : p.route.positions) EXPECT_GT(q.x, 6.8);
  // Without a start the largest island is routed.
  auto largest = mapping::planRoute(p.graph, g, std::nullopt, {});
  ASSERT_TRUE(largest.ok());
  EXPECT_EQ(largest->island, 0);
}

TEST(RouteRealMaps, WillowGarage) {
  BSVR_REQUIRE_EXTERNAL("maps/willow-full-0.05.pgm");
  const auto dir = test::scratchDir();
  {
    std::ofstream yaml(dir / "willow.yaml");
    yaml << "image: " << (test::externalDataDir() / "maps/willow-full-0.05.pgm").string() << "\n"
         << "resolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  auto grid = io::readMapYaml(dir / "willow.yaml");
  ASSERT_TRUE(grid.ok()) << grid.message();
  ASSERT_EQ(grid->width(), 1165);
  ASSERT_EQ(grid->height(), 945);
  core::SilentProgress progress;
  const auto t0 = std::chrono::steady_clock::now();
  auto graph = mapping::buildRouteGraph(*grid, {}, progress);
  ASSERT_TRUE(graph.ok()) << graph.message();
  const auto t1 = std::chrono::steady_clock::now();
  auto route = mapping::planRoute(*graph, *grid, std::nullopt, {});
  ASSERT_TRUE(route.ok()) << route.message();
  const auto t2 = std::chrono::steady_clock::now();
  const auto cov = mapping::computeCoverage(*grid, *route, {});
  const auto t3 = std::chrono::steady_clock::now();
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  std::size_t bigIslands = 0;
  for (const auto& i : graph->islands) bigIslands += i.area >= 1.0 ? 1 : 0;
  std::printf("willow: nodes A %zu B %zu C %zu, edges adjacent %zu reachable %zu; islands %zu (%zu >= 1 m^2), routed "
              "%d (%.1f m^2); route %zu entries, %.1f m, passed-by %zu, unvisited %zu; coverage %.2f %% (%zu/%zu, "
              "%zu poses); graph %.0f ms, route %.0f ms, coverage %.0f ms\n",
              graph->count(RouteNodeType::A), graph->count(RouteNodeType::B), graph->count(RouteNodeType::C),
              graph->count(RouteEdgeType::Adjacent), graph->count(RouteEdgeType::Reachable), graph->islands.size(),
              bigIslands, route->island, graph->islands[route->island].area, route->nodes.size(), route->length,
              route->passedBy.size(), route->unvisited.size(), 100 * cov.ratio, cov.seen, cov.total, cov.poses,
              ms(t0, t1), ms(t1, t2), ms(t2, t3));
  EXPECT_GT(graph->count(RouteNodeType::A), 100u);
  EXPECT_GT(graph->count(RouteNodeType::B), 0u);
  EXPECT_GT(graph->count(RouteNodeType::C), 0u);
  for (std::size_t k = 0; k + 1 < route->positions.size(); ++k)
    ASSERT_TRUE(mapping::segmentClear(*graph, *grid, route->positions[k], route->positions[k + 1])) << k;
  EXPECT_EQ(route->nodes.size(), 2 * route->reverseFrom + 1);
  EXPECT_GT(cov.ratio, 0.8);
  ASSERT_TRUE(mapping::writeRouteJson(*graph, *route, dir / "route.json").ok());
  const auto img = mapping::drawRoute(*grid, *graph, *route, 2);
  EXPECT_TRUE(io::writePng(img, dir / "willow-route.png").ok());
  EXPECT_TRUE(io::writePng(mapping::drawCoverage(*grid, *route, cov, 2), dir / "willow-coverage.png").ok());
  std::printf("willow pictures: %s\n", (dir / "willow-route.png").c_str());
}

TEST(RouteRealMaps, SampleBuildingCoverage) {
  core::SilentProgress progress;
  auto desc = building::readDescription(test::sourceDir() / "assets/buildings/office");
  ASSERT_TRUE(desc.ok()) << desc.message();
  auto b = building::generate(*desc, {}, progress);
  ASSERT_TRUE(b.ok()) << b.message();
  const auto& grid = b->grid;
  const glm::dvec2 start = b->rooms.empty() ? glm::dvec2(2.0, 6.0) : b->rooms.front().centre;
  const auto t0 = std::chrono::steady_clock::now();
  const auto p = plan(grid, start);
  const auto t1 = std::chrono::steady_clock::now();
  checkRoute(grid, p);
  std::printf("office: nodes A %zu B %zu C %zu, reachable edges %zu, islands %zu, route %.1f m (%zu entries), "
              "coverage %.2f %% (%zu/%zu), %.0f ms\n",
              p.graph.count(RouteNodeType::A), p.graph.count(RouteNodeType::B), p.graph.count(RouteNodeType::C),
              p.graph.count(RouteEdgeType::Reachable), p.graph.islands.size(), p.route.length, p.route.nodes.size(),
              100 * p.coverage.ratio, p.coverage.seen, p.coverage.total,
              std::chrono::duration<double, std::milli>(t1 - t0).count());
  EXPECT_GE(p.coverage.ratio, 0.95);
  // Every room is visited.
  for (const auto& room : b->rooms)
    EXPECT_TRUE(std::any_of(p.route.positions.begin(), p.route.positions.end(),
                            [&](const glm::dvec2& q) {
                              return q.x > room.min.x && q.x < room.max.x && q.y > room.min.y && q.y < room.max.y;
                            }))
        << room.name;
  const auto dir = test::scratchDir();
  writePicture(grid, p, "office", 4, dir);
  EXPECT_TRUE(io::writePng(mapping::drawCoverage(grid, p.route, p.coverage, 4), dir / "office-coverage.png").ok());
}
