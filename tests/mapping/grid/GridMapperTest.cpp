// Log-odds mapping from simulated scans at exact poses, scored cell by cell against the true grid.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

#include "GridTestSupport.h"
#include "bsvr/mapping/grid/GridMapper.h"

namespace bsvr::mapping {
namespace {

using test::Drive;
using test::MapScore;

GridMapperOptions boundsOf(const core::OccupancyGrid& g) {
  GridMapperOptions o;
  o.resolution = g.resolution();
  const glm::dvec2 lo(g.origin().translation().x, g.origin().translation().y);
  o.fixedBounds = GridMapperOptions::Bounds{lo, lo + glm::dvec2(g.width(), g.height()) * g.resolution()};
  return o;
}

void print(const char* what, const MapScore& s) {
  std::printf("[map] %s: precision %.4f, recall %.4f (%zu of %zu surface cells observed), observed free: %.4f free, "
              "%.5f occupied, %zu occupied cells\n",
              what, s.precision, s.recall, s.observedSurface, s.surface, s.freeAsFree, s.freeAsOccupied,
              s.mappedOccupied);
}

const Drive& boxDrive() {
  static const Drive d = test::simulateDrive(test::boxRoom(), core::Pose::fromXYYaw(1.0, 1.0, 0.0),
                                             {{7.0, 1.0}, {7.0, 3.2}, {4.0, 3.2}, {4.0, 5.0}, {7.0, 5.0}, {1.0, 5.0},
                                              {1.0, 1.0}},
                                             7, {.keepEvery = 3});
  return d;
}

TEST(GridMapper, BoxRoomMatchesTruth) {
  const test::World& world = test::boxRoom();
  const Drive& d = boxDrive();
  GridMapper mapper(boundsOf(world.coarse));
  for (std::size_t i = 0; i < d.truth.size(); ++i)
    for (const auto& s : d.scans[i]) ASSERT_TRUE(mapper.integrate(s, d.truth[i]).ok());
  EXPECT_EQ(mapper.integratedScans(), 2 * d.truth.size());
  const MapScore s = test::scoreMap(mapper.grid(), world.coarse, d.trueBeams);
  print("box room", s);
  EXPECT_GE(s.precision, 0.95);
  EXPECT_GE(s.recall, 0.95);
  // The loop sees the whole room: the observed surface is nearly all of it.
  EXPECT_GE(static_cast<double>(s.observedSurface), 0.95 * static_cast<double>(s.surface));
  EXPECT_GE(s.freeAsFree, 0.98);
  EXPECT_LE(s.freeAsOccupied, 0.001);
  // Outside the walls nothing was seen: unknown stays unknown.
  const core::OccupancyGrid& g = mapper.grid();
  int x = 0, y = 0;
  ASSERT_TRUE(g.worldToCell({-0.3, 3.0}, x, y));
  EXPECT_EQ(g.state(x, y), core::CellState::Unknown);
  EXPECT_EQ(g.logOdds(x, y), 0.0f);
}

TEST(GridMapper, GrowingMapExpandsAndAgreesWithTruth) {
  const test::World& world = test::boxRoom();
  const Drive& d = boxDrive();
  GridMapperOptions o;
  o.initialHalfExtent = 1.0;
  o.growthMargin = 1.0;
  GridMapper mapper(o);
  EXPECT_TRUE(mapper.grid().empty());
  int sizeAfterFirst = 0;
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    for (const auto& s : d.scans[i]) ASSERT_TRUE(mapper.integrate(s, d.truth[i]).ok());
    if (i == 0) sizeAfterFirst = mapper.grid().width() * mapper.grid().height();
  }
  const core::OccupancyGrid& g = mapper.grid();
  EXPECT_GT(g.width() * g.height(), 0);
  EXPECT_EQ(sizeAfterFirst, g.width() * g.height());  // the first scan already sees every wall
  // Every wall corner is inside the grown map.
  int x = 0, y = 0;
  for (glm::dvec2 p : {glm::dvec2(0.05, 0.05), glm::dvec2(7.95, 5.95), glm::dvec2(0.05, 5.95), glm::dvec2(7.95, 0.05)})
    EXPECT_TRUE(g.worldToCell(p, x, y)) << p.x << ", " << p.y;
  // Occupied cells lie on true walls (world positions; the grids need not share an origin).
  std::size_t occ = 0, good = 0;
  for (int cy = 0; cy < g.height(); ++cy)
    for (int cx = 0; cx < g.width(); ++cx) {
      if (g.state(cx, cy) != core::CellState::Occupied) continue;
      ++occ;
      const glm::dvec2 c = g.cellCentre(cx, cy);
      bool ok = false;
      for (double dy : {-0.05, 0.0, 0.05})
        for (double dx : {-0.05, 0.0, 0.05})
          if (world.coarse.worldToCell(c + glm::dvec2(dx, dy), x, y) && world.coarse.state(x, y) == core::CellState::Occupied)
            ok = true;
      good += ok ? 1 : 0;
    }
  ASSERT_GT(occ, 500u);
  EXPECT_GE(static_cast<double>(good) / occ, 0.95);
}

TEST(GridMapper, GrowsWhenTheRobotDrivesAway) {
  // A single wall seen from further and further east: the map must grow eastwards and keep old cells.
  GridMapperOptions o;
  o.initialHalfExtent = 2.0;
  o.growthMargin = 2.0;
  GridMapper mapper(o);
  const std::vector<test::WallRect> walls{{{-1.0, 1.0}, {40.0, 1.2}}};
  const core::OccupancyGrid truth = test::rasterise(walls, {-2.0, -2.0}, {41.0, 3.0}, 0.01);
  test::ScanSimulator sim(truth, {}, 3);
  int firstX = 0, firstY = 0;
  for (int k = 0; k <= 30; ++k) {
    const core::Pose pose = core::Pose::fromXYYaw(k * 1.0, 0.0, 0.0);
    for (const auto& s : sim.scan(pose, k)) ASSERT_TRUE(mapper.integrate(s, pose).ok());
    if (k == 0) {
      ASSERT_TRUE(mapper.grid().worldToCell({0.0, 1.0}, firstX, firstY));
    }
  }
  int x = 0, y = 0;
  ASSERT_TRUE(mapper.grid().worldToCell({30.0, 1.02}, x, y));
  EXPECT_EQ(mapper.grid().state(x, y), core::CellState::Occupied);
  ASSERT_TRUE(mapper.grid().worldToCell({0.0, 1.02}, x, y));
  EXPECT_EQ(mapper.grid().state(x, y), core::CellState::Occupied);
  ASSERT_TRUE(mapper.grid().worldToCell({15.0, 0.5}, x, y));
  EXPECT_EQ(mapper.grid().state(x, y), core::CellState::Free);
}

core::LaserScan oneBeam(double angle, float range) {
  core::LaserScan s;  // mount: the identity
  s.sensor = "test";
  s.angleMin = angle;
  s.ranges.push_back(range);
  return s;
}

TEST(GridMapper, HitMeansTrackEndpointsAndSurviveGrowth) {
  GridMapperOptions o;
  o.initialHalfExtent = 2.0;
  o.growthMargin = 1.0;
  o.trackHitMeans = true;
  GridMapper mapper(o);
  const core::Pose base = core::Pose::fromXYYaw(0.0, 0.0, 0.0);
  // Two hits in one 5 cm cell, at x = 1.012 and 1.018 along y = 0.013 (angle atan2(0.013, x)).
  const glm::dvec2 e1(1.012, 0.013), e2(1.018, 0.013);
  for (const glm::dvec2& e : {e1, e2})
    ASSERT_TRUE(mapper.integrate(oneBeam(std::atan2(e.y, e.x), static_cast<float>(glm::length(e))), base).ok());
  auto meanAt = [&](const glm::dvec2& world, glm::vec3& m) {
    int x = 0, y = 0;
    if (!mapper.grid().worldToCell(world, x, y)) return false;
    m = mapper.hitMeans()[mapper.grid().index(x, y)];
    const glm::dvec2 corner = mapper.grid().cellCentre(x, y) - glm::dvec2(0.5 * o.resolution);
    m.x = static_cast<float>(corner.x + m.x * o.resolution);
    m.y = static_cast<float>(corner.y + m.y * o.resolution);
    return true;
  };
  ASSERT_EQ(mapper.hitMeans().size(), static_cast<std::size_t>(mapper.grid().width()) * mapper.grid().height());
  glm::vec3 m;
  ASSERT_TRUE(meanAt(e1, m));
  EXPECT_FLOAT_EQ(m.z, 2.0f);
  EXPECT_NEAR(m.x, 0.5 * (e1.x + e2.x), 1e-4);
  EXPECT_NEAR(m.y, 0.013, 1e-4);
  // A hit far to the west grows the map; the cell keeps its mean, the new cell has its own.
  const glm::dvec2 far(-6.02, 0.0);
  const core::Pose west = core::Pose::fromXYYaw(-4.0, 0.0, 0.0);
  ASSERT_TRUE(mapper.integrate(oneBeam(std::numbers::pi, 2.02f), west).ok());
  ASSERT_EQ(mapper.hitMeans().size(), static_cast<std::size_t>(mapper.grid().width()) * mapper.grid().height());
  ASSERT_TRUE(meanAt(e1, m));
  EXPECT_FLOAT_EQ(m.z, 2.0f);
  EXPECT_NEAR(m.x, 0.5 * (e1.x + e2.x), 1e-4);
  ASSERT_TRUE(meanAt(far, m));
  EXPECT_FLOAT_EQ(m.z, 1.0f);
  EXPECT_NEAR(m.x, -6.02, 1e-4);
  // A cell crossed but never hit has no hits.
  ASSERT_TRUE(meanAt({0.5, 0.0}, m));
  EXPECT_EQ(m.z, 0.0f);
  // Without the option nothing is kept.
  GridMapper plain;
  ASSERT_TRUE(plain.integrate(oneBeam(0.0, 1.0f), base).ok());
  EXPECT_TRUE(plain.hitMeans().empty());
}

TEST(GridMapper, OfficeMatchesTruthAndIsFast) {
  const test::World& world = test::office();
  ASSERT_NEAR(world.coarse.origin().yaw(), 0.0, 1e-12);
  // Scans every 0.3 s along the localisation tests' route (mapping needs no 10 Hz).
  const Drive d = test::simulateDrive(world, test::officeStart(), test::officeRoute(), 42, {.keepEvery = 3});
  GridMapper mapper(boundsOf(world.coarse));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < d.truth.size(); ++i)
    for (const auto& s : d.scans[i]) ASSERT_TRUE(mapper.integrate(s, d.truth[i]).ok());
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / d.truth.size();
  std::printf("[map] office: %zu scan pairs over %.1f m, integrate %.3f ms per scan pair (2 x %zu beams)\n",
              d.truth.size(), d.length, ms, d.scans[0][0].ranges.size());
  const MapScore s = test::scoreMap(mapper.grid(), world.coarse, d.trueBeams);
  print("office", s);
  EXPECT_GE(s.precision, 0.95);
  EXPECT_GE(s.recall, 0.95);
  EXPECT_GE(s.freeAsFree, 0.98);
  EXPECT_LE(s.freeAsOccupied, 0.001);
  EXPECT_GT(s.observedSurface, 1000u);
}

}  // namespace
}  // namespace bsvr::mapping
