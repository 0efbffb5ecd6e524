#include "GridTestSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "TestSupport.h"
#include "bsvr/building/Description.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Progress.h"

namespace bsvr::test {

namespace {

std::vector<WallRect> boxWalls() {
  return {
      {{0.0, 0.0}, {8.0, 0.2}},  // south
      {{0.0, 5.8}, {8.0, 6.0}},  // north
      {{0.0, 0.0}, {0.2, 6.0}},  // west
      {{7.8, 0.0}, {8.0, 6.0}},  // east
      {{2.6, 2.3}, {3.0, 2.7}},  // pillar
      {{5.8, 4.0}, {7.8, 4.15}},  // partial wall from the east
  };
}

}  // namespace

const World& boxRoom() {
  static const World w = [] {
    World out;
    const glm::dvec2 lo(-0.5, -0.5), hi(8.5, 6.5);
    const WallRect interior{{0.0, 0.0}, {8.0, 6.0}};
    out.fine = rasterise(boxWalls(), lo, hi, 0.01, &interior);
    out.coarse = rasterise(boxWalls(), lo, hi, 0.05, &interior);
    return out;
  }();
  return w;
}

const World& office() {
  static const std::unique_ptr<World> w = []() -> std::unique_ptr<World> {
    auto desc = building::readDescription(sourceDir() / "assets/buildings/office");
    if (!desc) {
      ADD_FAILURE() << desc.message();
      return nullptr;
    }
    auto out = std::make_unique<World>();
    core::SilentProgress progress;
    for (double res : {0.01, 0.05}) {
      building::GenerateOptions opts;
      opts.gridResolution = res;
      opts.gridMarginCells = res < 0.02 ? 20 : 10;
      auto b = building::generate(*desc, opts, progress);
      if (!b) {
        ADD_FAILURE() << b.message();
        return nullptr;
      }
      (res < 0.02 ? out->fine : out->coarse) = std::move(b->grid);
    }
    return out;
  }();
  BSVR_ASSERT(w != nullptr, "office(): generation failed");
  return *w;
}

Drive simulateDrive(const World& world, const core::Pose& start, const std::vector<glm::dvec2>& waypoints,
                    unsigned long long seed, const DriveOptions& options) {
  Drive d;
  const std::vector<core::Pose> truth = followWaypoints(start, waypoints, 0.1);
  const std::vector<core::Pose> odom = driftingOdometry(truth, options.scaleError, options.yawDriftPerMetre, seed + 1);
  ScanSimulator sim(world.fine, {}, seed);
  const std::size_t every = static_cast<std::size_t>(std::max(1, options.keepEvery));
  for (std::size_t i = 0; i < truth.size(); i += every) {
    if (options.maxSteps && d.truth.size() >= options.maxSteps) break;
    if (!d.truth.empty()) d.length += core::Pose::translationDistance(d.truth.back(), truth[i]);
    d.truth.push_back(truth[i]);
    d.odometry.push_back(odom[i]);
    d.scans.push_back(sim.scan(truth[i], 0.1 * static_cast<double>(i)));
    const auto& beams = sim.lastTrueBeams();
    for (std::size_t k = 0; k < beams.size(); k += 4) d.trueBeams.push_back(beams[k]);
  }
  return d;
}

const std::vector<glm::dvec2>& officeRoute() {
  static const std::vector<glm::dvec2> r{{10.5, 6.0}, {10.5, 8.5}, {12.5, 9.5}, {10.5, 8.5},
                                         {10.5, 6.0}, {17.0, 6.0}, {17.0, 8.5}, {18.5, 10.0}};
  return r;
}

const Drive& officeDrive() {
  static const Drive d = simulateDrive(office(), officeStart(), officeRoute(), 42);
  return d;
}

MapScore scoreMap(const core::OccupancyGrid& mapped, const core::OccupancyGrid& truth,
                  const std::vector<ScanSimulator::Beam>& trueBeams) {
  MapScore s;
  const int W = truth.width(), H = truth.height();
  EXPECT_EQ(mapped.width(), W);
  EXPECT_EQ(mapped.height(), H);
  if (mapped.width() != W || mapped.height() != H) return s;
  auto occ = [](const core::OccupancyGrid& g, int x, int y) {
    return g.contains(x, y) && g.state(x, y) == core::CellState::Occupied;
  };
  auto near = [&](const core::OccupancyGrid& g, int x, int y, int r) {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx)
        if (occ(g, x + dx, y + dy)) return true;
    return false;
  };
  // Cells a true beam saw: its endpoint cell (observed wall) and the cells it crossed (observed free).
  std::vector<std::uint8_t> seenWall(static_cast<std::size_t>(W) * H, 0), seenFree(seenWall.size(), 0);
  for (const auto& b : trueBeams) {
    int x = 0, y = 0;
    if (truth.worldToCell(b.end, x, y)) seenWall[truth.index(x, y)] = 1;
    const double len = glm::length(b.end - b.origin);
    for (double t = 0.0; t < len - 0.1; t += 0.02)
      if (truth.worldToCell(b.origin + (b.end - b.origin) * (t / len), x, y)) seenFree[truth.index(x, y)] = 1;
  }
  std::size_t hitPrecision = 0, observed = 0, found = 0, freeCount = 0, freeFree = 0, freeOcc = 0;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      if (occ(mapped, x, y)) {
        ++s.mappedOccupied;
        hitPrecision += near(truth, x, y, 1) ? 1 : 0;
      }
      const bool t = occ(truth, x, y);
      if (t) {
        bool surface = false;
        for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}})
          surface = surface || (truth.contains(x + dx, y + dy) && truth.state(x + dx, y + dy) == core::CellState::Free);
        if (!surface) continue;
        ++s.surface;
        // Observed: a true endpoint fell in this cell or a 4-neighbour (endpoints sit on the face).
        bool seen = false;
        for (int dy = -1; dy <= 1 && !seen; ++dy)
          for (int dx = -1; dx <= 1 && !seen; ++dx)
            seen = truth.contains(x + dx, y + dy) && seenWall[truth.index(x + dx, y + dy)];
        if (!seen) continue;
        ++observed;
        found += near(mapped, x, y, 1) ? 1 : 0;
      } else if (truth.state(x, y) == core::CellState::Free && seenFree[truth.index(x, y)] && !near(truth, x, y, 2)) {
        ++freeCount;
        freeFree += mapped.state(x, y) == core::CellState::Free ? 1 : 0;
        freeOcc += occ(mapped, x, y) ? 1 : 0;
      }
    }
  s.observedSurface = observed;
  s.precision = s.mappedOccupied ? static_cast<double>(hitPrecision) / s.mappedOccupied : 0.0;
  s.recall = observed ? static_cast<double>(found) / observed : 0.0;
  s.freeAsFree = freeCount ? static_cast<double>(freeFree) / freeCount : 0.0;
  s.freeAsOccupied = freeCount ? static_cast<double>(freeOcc) / freeCount : 0.0;
  return s;
}

}  // namespace bsvr::test
