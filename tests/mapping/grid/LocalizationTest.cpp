// Localisation on the sample office: a ~30 m drive with drifting odometry (3 % of distance,
// 1 deg/m), the Localizer run at 10 Hz, errors against the simulator's truth.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "GridTestSupport.h"
#include "bsvr/mapping/grid/GridMapper.h"
#include "bsvr/mapping/grid/Localizer.h"

namespace bsvr::mapping {
namespace {

using test::Drive;

constexpr double kDeg = std::numbers::pi / 180.0;

struct RunStats {
  double rmsPos = 0.0, maxPos = 0.0, rmsYawDeg = 0.0, maxYawDeg = 0.0;
  double finalPos = 0.0, finalYawDeg = 0.0;
  double msPerUpdate = 0.0;
  double matchedShare = 0.0;
  std::vector<core::Pose> estimates;
};

// Runs the localizer over the drive; errors are accumulated from step `skip` on.
RunStats run(Localizer& loc, const Drive& d, std::size_t skip, std::size_t steps = 0) {
  RunStats r;
  const std::size_t n = steps ? std::min(steps, d.truth.size()) : d.truth.size();
  double sumPos = 0.0, sumYaw = 0.0, ms = 0.0;
  std::size_t counted = 0, matched = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto e = loc.update(d.odometry[i], d.scans[i]);
    ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_TRUE(e.ok()) << (e.ok() ? "" : e.message());
    if (!e) return r;
    r.estimates.push_back(e->pose);
    matched += e->scanMatched ? 1 : 0;
    const double ep = core::Pose::translationDistance(e->pose, d.truth[i]);
    const double ey = std::abs(wrapAngle(e->pose.yaw() - d.truth[i].yaw())) / kDeg;
    r.finalPos = ep;
    r.finalYawDeg = ey;
    if (i < skip) continue;
    ++counted;
    sumPos += ep * ep;
    sumYaw += ey * ey;
    r.maxPos = std::max(r.maxPos, ep);
    r.maxYawDeg = std::max(r.maxYawDeg, ey);
  }
  r.rmsPos = counted ? std::sqrt(sumPos / counted) : 0.0;
  r.rmsYawDeg = counted ? std::sqrt(sumYaw / counted) : 0.0;
  r.msPerUpdate = ms / n;
  r.matchedShare = static_cast<double>(matched) / n;
  return r;
}

void print(const char* what, const RunStats& r, const Drive& d) {
  std::printf("[loc] %s: %zu updates over %.1f m: position RMS %.2f cm (max %.2f cm), yaw RMS %.3f deg (max %.3f deg), "
              "final %.2f cm / %.3f deg, scan-matched %.0f %%, %.2f ms per scan pair\n",
              what, r.estimates.size(), d.length, 100.0 * r.rmsPos, 100.0 * r.maxPos, r.rmsYawDeg, r.maxYawDeg,
              100.0 * r.finalPos, r.finalYawDeg, 100.0 * r.matchedShare, r.msPerUpdate);
}

double odomDrift(const Drive& d) {
  // Odometry mapped into the map frame at the start, compared with the truth at the end.
  const core::Pose odomInMap = d.truth.front() * d.odometry.front().inverse() * d.odometry.back();
  return core::Pose::translationDistance(odomInMap, d.truth.back());
}

TEST(Localizer, OfficeDriveReachesCentimetres) {
  const Drive& d = test::officeDrive();
  ASSERT_GT(d.length, 20.0);
  std::printf("[loc] odometry alone drifts %.2f m over the %.1f m drive\n", odomDrift(d), d.length);
  auto loc = Localizer::create(test::office().coarse);
  ASSERT_TRUE(loc.ok()) << loc.message();
  // Start 8 cm and 3 degrees off, with a matching uncertainty.
  const core::Pose start = d.truth[0] * core::Pose::fromXYYaw(0.06, -0.05, 3.0 * kDeg);
  loc->initialize(start, diagonalCovariance(0.1, 0.1, 5.0 * kDeg));
  const RunStats r = run(*loc, d, 10);
  print("office, truth map", r, d);
  EXPECT_LE(r.rmsPos, 0.03);
  EXPECT_LE(r.rmsYawDeg, 1.0);
  EXPECT_LE(r.maxPos, 0.10);
  EXPECT_GE(r.matchedShare, 0.9);
}

// A grid made without hits (the building's own grid, as `bsvr capture --grid` gets it): matching to
// the walls' cell faces towards free space (boundaryHitMeans) instead of to cell centres removes the
// half-cell pull into every wall.
TEST(Localizer, OnAGivenGridWallFacesBeatCellCentres) {
  const Drive& d = test::officeDrive();
  const core::OccupancyGrid& grid = test::office().coarse;
  const CellHitMeans faces = boundaryHitMeans(grid);
  ASSERT_EQ(faces.size(), static_cast<std::size_t>(grid.width()) * grid.height());
  // Every Occupied cell next to a Free one has a face; no other cell has one.
  std::size_t withFace = 0;
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      const glm::vec3 m = faces[grid.index(x, y)];
      if (m.z > 0) {
        ++withFace;
        ASSERT_EQ(grid.state(x, y), core::CellState::Occupied);
        ASSERT_TRUE(m.x >= 0 && m.x <= 1 && m.y >= 0 && m.y <= 1);
        // On an edge, or (two faces or more) inside the cell.
        if (m.z == 1) ASSERT_TRUE(m.x == 0 || m.x == 1 || m.y == 0 || m.y == 1) << m.x << "," << m.y;
      }
    }
  EXPECT_GT(withFace, 100u);
  const core::Pose start = d.truth[0] * core::Pose::fromXYYaw(0.04, -0.03, 2.0 * kDeg);
  auto centres = Localizer::create(grid);
  auto walls = Localizer::create(grid, faces);
  ASSERT_TRUE(centres.ok() && walls.ok());
  centres->initialize(start, diagonalCovariance(0.1, 0.1, 5.0 * kDeg));
  walls->initialize(start, diagonalCovariance(0.1, 0.1, 5.0 * kDeg));
  const RunStats a = run(*centres, d, 10), b = run(*walls, d, 10);
  print("office, truth grid, cell centres", a, d);
  print("office, truth grid, wall faces", b, d);
  EXPECT_LT(b.rmsPos, 0.5 * a.rmsPos);  // measured 1.69 cm -> 0.40 cm
  EXPECT_LE(b.rmsPos, 0.01);
}

TEST(Localizer, OfficeDriveOnTheMappedGrid) {
  // The capture session localises on the grid it mapped itself: build it from a first drive at exact
  // poses, then localise a second, differently noisy drive on it.
  const test::World& world = test::office();
  const Drive& d = test::officeDrive();
  GridMapperOptions mo;
  mo.resolution = world.coarse.resolution();
  GridMapper mapper(mo);
  const Drive mapping = test::simulateDrive(world, test::officeStart(), test::officeRoute(), 1001, {.keepEvery = 4});
  for (std::size_t i = 0; i < mapping.truth.size(); ++i)
    for (const auto& s : mapping.scans[i]) ASSERT_TRUE(mapper.integrate(s, mapping.truth[i]).ok());
  auto loc = Localizer::create(mapper.grid());
  ASSERT_TRUE(loc.ok()) << loc.message();
  loc->initialize(d.truth[0] * core::Pose::fromXYYaw(-0.05, 0.05, -2.0 * kDeg), diagonalCovariance(0.1, 0.1, 0.08));
  const RunStats r = run(*loc, d, 10);
  print("office, mapped grid", r, d);
  EXPECT_LE(r.rmsPos, 0.03);
  EXPECT_LE(r.rmsYawDeg, 1.0);
}

TEST(Localizer, SubCellWallsBeatCellCentresOnTheMappedGrid) {
  // The same mapped-grid drive, the grid built with per-cell mean endpoints: the scan matcher then
  // aligns to the sub-cell wall lines instead of to 5 cm cell centres and must do clearly better.
  const test::World& world = test::office();
  const Drive& d = test::officeDrive();
  GridMapperOptions mo;
  mo.resolution = world.coarse.resolution();
  mo.trackHitMeans = true;
  GridMapper mapper(mo);
  const Drive mapping = test::simulateDrive(world, test::officeStart(), test::officeRoute(), 1001, {.keepEvery = 4});
  for (std::size_t i = 0; i < mapping.truth.size(); ++i)
    for (const auto& s : mapping.scans[i]) ASSERT_TRUE(mapper.integrate(s, mapping.truth[i]).ok());
  ASSERT_EQ(mapper.hitMeans().size(), static_cast<std::size_t>(mapper.grid().width()) * mapper.grid().height());
  const core::Pose start = d.truth[0] * core::Pose::fromXYYaw(-0.05, 0.05, -2.0 * kDeg);
  auto centres = Localizer::create(mapper.grid());
  auto subCell = Localizer::create(mapper.grid(), mapper.hitMeans());
  ASSERT_TRUE(centres.ok()) << centres.message();
  ASSERT_TRUE(subCell.ok()) << subCell.message();
  EXPECT_FALSE(centres->field().hasWallPoints());
  EXPECT_TRUE(subCell->field().hasWallPoints());
  centres->initialize(start, diagonalCovariance(0.1, 0.1, 0.08));
  subCell->initialize(start, diagonalCovariance(0.1, 0.1, 0.08));
  const RunStats rc = run(*centres, d, 10);
  const RunStats rs = run(*subCell, d, 10);
  print("office, mapped grid, cell centres", rc, d);
  print("office, mapped grid, sub-cell walls", rs, d);
  EXPECT_LE(rs.rmsPos, 0.01);
  EXPECT_LE(rs.rmsYawDeg, 0.1);
  EXPECT_LE(rs.maxPos, 0.05);
  EXPECT_GE(rs.matchedShare, 0.9);
  EXPECT_LT(rs.rmsPos, 0.5 * rc.rmsPos);
}

TEST(Localizer, RecoversFromLargeInitialError) {
  const Drive d = test::simulateDrive(test::office(), test::officeStart(), test::officeRoute(), 42, {.maxSteps = 200});
  LocalizerOptions o;
  o.filter.particles = 4000;
  auto loc = Localizer::create(test::office().coarse, o);
  ASSERT_TRUE(loc.ok()) << loc.message();
  // 0.6 m and 20 degrees off, told the uncertainty is that wide.
  loc->initialize(d.truth[0] * core::Pose::fromXYYaw(0.45, -0.4, 20.0 * kDeg), diagonalCovariance(0.5, 0.5, 0.4));
  const RunStats r = run(*loc, d, 60, 200);
  print("office, 0.6 m / 20 deg initial error (after 6 s)", r, d);
  EXPECT_LE(r.rmsPos, 0.05);
  EXPECT_LE(r.maxYawDeg, 2.0);
}

TEST(Localizer, GlobalLocalisationInTheBoxRoom) {
  const test::World& world = test::boxRoom();
  const Drive d = test::simulateDrive(world, core::Pose::fromXYYaw(1.5, 1.2, 0.4),
                                      {{6.5, 1.2}, {6.5, 3.0}, {4.0, 3.0}}, 11, {.maxSteps = 150});
  LocalizerOptions o;
  o.filter.globalParticles = 30000;
  auto loc = Localizer::create(world.coarse, o);
  ASSERT_TRUE(loc.ok()) << loc.message();
  ASSERT_TRUE(loc->initializeGlobal().ok());
  const RunStats r = run(*loc, d, 50, 150);
  print("box room, global initialisation (after 5 s)", r, d);
  EXPECT_LE(r.finalPos, 0.05);
  EXPECT_LE(r.finalYawDeg, 1.0);
  EXPECT_LE(r.rmsPos, 0.05);
}

TEST(Localizer, SameSeedSameEstimates) {
  const Drive d = test::simulateDrive(test::office(), test::officeStart(), test::officeRoute(), 42, {.maxSteps = 60});
  auto runOnce = [&](std::uint64_t seed) {
    LocalizerOptions o;
    o.filter.seed = seed;
    auto loc = Localizer::create(test::office().coarse, o);
    EXPECT_TRUE(loc.ok());
    loc->initialize(d.truth[0], diagonalCovariance(0.1, 0.1, 0.05));
    return run(*loc, d, 0, 60).estimates;
  };
  const auto a = runOnce(5), b = runOnce(5), c = runOnce(6);
  ASSERT_EQ(a.size(), 60u);
  ASSERT_EQ(b.size(), 60u);
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].translation().x, b[i].translation().x) << i;
    EXPECT_EQ(a[i].translation().y, b[i].translation().y) << i;
    EXPECT_EQ(a[i].yaw(), b[i].yaw()) << i;
    differs = differs || a[i].translation().x != c[i].translation().x;
  }
  EXPECT_TRUE(differs) << "another seed should give other particles";
}

}  // namespace
}  // namespace bsvr::mapping

namespace bsvr::mapping {
namespace {

TEST(MonteCarloLocalizer, KldSamplingShrinksTheCloudAndTracks) {
  // The filter alone (no scan matcher): KLD-sampling cuts the particle count once the cloud gathers,
  // and the mean still tracks within a few centimetres.
  const test::World& world = test::boxRoom();
  const Drive d = test::simulateDrive(world, core::Pose::fromXYYaw(1.5, 1.2, 0.4), {{6.5, 1.2}, {6.5, 3.0}}, 12,
                                      {.maxSteps = 120});
  auto field = LikelihoodField::create(world.coarse);
  ASSERT_TRUE(field.ok());
  MonteCarloLocalizerOptions o;
  o.kldSampling = true;
  o.particles = 5000;
  o.minParticles = 200;
  o.maxParticles = 5000;
  MonteCarloLocalizer mcl(std::make_shared<const LikelihoodField>(std::move(field).value()), o);
  mcl.initialize(d.truth[0], diagonalCovariance(0.3, 0.3, 0.2));
  double sumSq = 0.0;
  std::size_t counted = 0, minCount = mcl.particles().size();
  for (std::size_t i = 0; i < d.truth.size(); ++i) {
    if (i > 0) mcl.predict(d.odometry[i - 1], d.odometry[i]);
    ASSERT_TRUE(mcl.correct(d.scans[i]));
    minCount = std::min(minCount, mcl.particles().size());
    if (i < 30) continue;
    const ParticleEstimate e = mcl.estimate();
    const double err = core::Pose::translationDistance(e.mean.toPose(), d.truth[i]);
    sumSq += err * err;
    ++counted;
  }
  const double rms = std::sqrt(sumSq / counted);
  std::printf("[loc] particle filter alone (KLD): position RMS %.2f cm, particles 5000 -> %zu, %zu resamplings\n",
              100.0 * rms, minCount, mcl.resampleCount());
  EXPECT_LT(minCount, 2000u);
  EXPECT_GE(minCount, o.minParticles);
  EXPECT_GT(mcl.resampleCount(), 0u);
  EXPECT_LE(rms, 0.08);
}

}  // namespace
}  // namespace bsvr::mapping
