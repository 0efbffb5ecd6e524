// Bad input: NaN and out-of-range beams, empty scans, poses far outside the map, empty or wall-less
// maps, an uninitialised localizer — no crash, ignored beams, and a clear error where one is due.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "GridTestSupport.h"
#include "bsvr/mapping/grid/GridMapper.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/grid/Localizer.h"
#include "bsvr/mapping/grid/ScanMatcher.h"

namespace bsvr::mapping {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::vector<core::LaserScan> boxScans(const core::Pose& pose, unsigned long long seed = 9) {
  test::ScanSimulator sim(test::boxRoom().fine, {}, seed);
  return sim.scan(pose, 0.0);
}

std::shared_ptr<const LikelihoodField> boxField() {
  static const auto f = std::make_shared<const LikelihoodField>(LikelihoodField::create(test::boxRoom().coarse).value());
  return f;
}

TEST(GridBadInput, InvalidBeamsAreIgnoredByTheMapper) {
  const core::Pose pose = core::Pose::fromXYYaw(2.0, 4.0, 0.3);
  auto scans = boxScans(pose);
  GridMapperOptions o;
  o.fixedBounds = GridMapperOptions::Bounds{{-0.5, -0.5}, {8.5, 6.5}};
  GridMapper clean(o), dirty(o);
  for (const auto& s : scans) ASSERT_TRUE(clean.integrate(s, pose).ok());
  // The same scans with extra garbage beams appended: NaN, negative, below rangeMin.
  for (auto& s : scans) {
    s.ranges.insert(s.ranges.end(), {kNaN, -1.0f, 0.01f, kNaN});
    ASSERT_TRUE(dirty.integrate(s, pose).ok());
  }
  EXPECT_EQ(clean.grid().logOddsData(), dirty.grid().logOddsData());
  EXPECT_EQ(clean.integratedBeams(), dirty.integratedBeams());

  // An all-NaN scan and an empty scan change nothing.
  core::LaserScan nan = scans[0];
  std::fill(nan.ranges.begin(), nan.ranges.end(), kNaN);
  core::LaserScan empty = scans[0];
  empty.ranges.clear();
  ASSERT_TRUE(dirty.integrate(nan, pose).ok());
  ASSERT_TRUE(dirty.integrate(empty, pose).ok());
  EXPECT_EQ(clean.grid().logOddsData(), dirty.grid().logOddsData());
}

TEST(GridBadInput, BeyondMaxRangeClearsButAddsNoHit) {
  core::LaserScan s;
  s.sensor = "front";
  s.angleMin = -0.1;
  s.angleIncrement = 0.01;
  s.rangeMax = 10.0;
  s.ranges.assign(21, 50.0f);  // beyond rangeMax: no return
  GridMapperOptions o;
  o.fixedBounds = GridMapperOptions::Bounds{{-1.0, -2.0}, {20.0, 2.0}};
  o.noReturnClearRange = 4.0;
  GridMapper mapper(o);
  ASSERT_TRUE(mapper.integrate(s, core::Pose::identity()).ok());
  const auto counts = mapper.grid().counts();
  EXPECT_EQ(counts.occupied, 0u);
  EXPECT_GT(counts.free, 0u);
  // Cleared up to 4 m, not beyond.
  int x = 0, y = 0;
  ASSERT_TRUE(mapper.grid().worldToCell({3.5, 0.0}, x, y));
  EXPECT_LT(mapper.grid().logOdds(x, y), 0.0f);
  ASSERT_TRUE(mapper.grid().worldToCell({4.5, 0.0}, x, y));
  EXPECT_EQ(mapper.grid().logOdds(x, y), 0.0f);
  // Infinity is a no-return too.
  s.ranges.assign(21, std::numeric_limits<float>::infinity());
  ASSERT_TRUE(mapper.integrate(s, core::Pose::identity()).ok());
  EXPECT_EQ(mapper.grid().counts().occupied, 0u);
}

TEST(GridBadInput, PosesFarOutsideTheMap) {
  const auto scans = boxScans(core::Pose::fromXYYaw(2.0, 2.0, 0.0));
  // Fixed map: beams that never cross it change nothing and are not an error.
  GridMapperOptions fixed;
  fixed.fixedBounds = GridMapperOptions::Bounds{{-0.5, -0.5}, {8.5, 6.5}};
  GridMapper a(fixed);
  ASSERT_TRUE(a.integrate(scans[0], core::Pose::fromXYYaw(1e6, -1e6, 0.0)).ok());
  EXPECT_EQ(a.grid().counts().unknown, a.grid().cellCount());
  // Growing map: a pose 1e6 m away would make a map beyond maxExtent: an error, nothing changed.
  GridMapper b;
  ASSERT_TRUE(b.integrate(scans[0], core::Pose::fromXYYaw(2.0, 2.0, 0.0)).ok());
  const auto before = b.grid().logOddsData();
  auto st = b.integrate(scans[0], core::Pose::fromXYYaw(1e6, 0.0, 0.0));
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("maxExtent"), std::string::npos) << st.message();
  EXPECT_EQ(b.grid().logOddsData(), before);
  // A non-finite pose is an error too.
  auto nanPose = b.integrate(scans[0], core::Pose::fromXYYaw(std::nan(""), 0.0, 0.0));
  ASSERT_FALSE(nanPose.ok());
  EXPECT_NE(nanPose.message().find("not finite"), std::string::npos) << nanPose.message();

  // The field scores a far pose as all-outside (finite, at the floor), the matcher refuses it.
  const auto field = boxField();
  const double far = field->logLikelihood(scans[0], core::Pose::fromXYYaw(1e6, 1e6, 0.0), 10);
  const double near = field->logLikelihood(scans[0], core::Pose::fromXYYaw(2.0, 2.0, 0.0), 10);
  EXPECT_TRUE(std::isfinite(far));
  EXPECT_LT(far, near);
  ScanMatcher matcher(field);
  auto m = matcher.match(scans, core::Pose::fromXYYaw(1e6, 1e6, 0.0));
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("within"), std::string::npos) << m.message();
}

TEST(GridBadInput, LikelihoodFieldOnEmptyOrWallLessGrids) {
  auto empty = LikelihoodField::create(core::OccupancyGrid{});
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.message().find("empty"), std::string::npos);
  core::OccupancyGrid unknownOnly(20, 20, 0.05);
  auto none = LikelihoodField::create(unknownOnly);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no occupied cell"), std::string::npos) << none.message();
  auto loc = Localizer::create(unknownOnly);
  ASSERT_FALSE(loc.ok());
  EXPECT_NE(loc.message().find("Localizer::create()"), std::string::npos) << loc.message();
  LikelihoodFieldOptions bad;
  bad.sigmaHit = 0.0;
  EXPECT_FALSE(LikelihoodField::create(test::boxRoom().coarse, bad).ok());
}

TEST(GridBadInput, LikelihoodFieldDistancesAreExact) {
  // One occupied cell: distances are Euclidean between cell centres, capped at maxDistance.
  core::OccupancyGrid g(40, 40, 0.05);
  g.setProbability(10, 10, 0.99);
  auto f = LikelihoodField::create(g);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_NEAR(f->distance(g.cellCentre(10, 10)), 0.0, 1e-6);
  EXPECT_NEAR(f->distance(g.cellCentre(13, 14)), 0.25, 1e-5);
  EXPECT_NEAR(f->distance(g.cellCentre(39, 39)), std::min(2.0, 0.05 * std::hypot(29.0, 29.0)), 1e-5);
  EXPECT_NEAR(f->distance({100.0, 100.0}), f->options().maxDistance, 1e-12);
  glm::dvec2 grad;
  const double d = f->interpolatedDistance(g.cellCentre(16, 10) + glm::dvec2(0.01, 0.0), &grad);
  EXPECT_NEAR(d, 0.31, 1e-5);
  EXPECT_NEAR(grad.x, 1.0, 1e-6);
  EXPECT_NEAR(grad.y, 0.0, 0.1);  // one-sided difference across the centre row
}

TEST(GridBadInput, LocalizerWithoutInitialisationOrUsableScans) {
  auto loc = Localizer::create(test::boxRoom().coarse);
  ASSERT_TRUE(loc.ok());
  auto before = loc->update(core::Pose::identity(), boxScans(core::Pose::fromXYYaw(2.0, 2.0, 0.0)));
  ASSERT_FALSE(before.ok());
  EXPECT_NE(before.message().find("initialize"), std::string::npos);

  const core::Pose truth = core::Pose::fromXYYaw(2.0, 2.0, 0.0);
  loc->initialize(truth, diagonalCovariance(0.05, 0.05, 0.03));
  // All-NaN and empty scans: a prediction-only estimate, not a failure, and no jump.
  auto scans = boxScans(truth);
  for (auto& s : scans) std::fill(s.ranges.begin(), s.ranges.end(), kNaN);
  auto e1 = loc->update(core::Pose::identity(), scans);
  ASSERT_TRUE(e1.ok()) << e1.message();
  EXPECT_FALSE(e1->scanMatched);
  EXPECT_LT(core::Pose::translationDistance(e1->pose, truth), 0.1);
  auto e2 = loc->update(core::Pose::identity(), {});
  ASSERT_TRUE(e2.ok());
  EXPECT_FALSE(e2->scanMatched);
  // A non-finite odometry pose is refused.
  auto e3 = loc->update(core::Pose::fromXYYaw(std::nan(""), 0.0, 0.0), boxScans(truth));
  ASSERT_FALSE(e3.ok());
  // Then real scans bring it back to centimetres.
  core::Pose last;
  for (int i = 0; i < 10; ++i) {
    auto e = loc->update(core::Pose::identity(), boxScans(truth, 100 + i));
    ASSERT_TRUE(e.ok());
    last = e->pose;
  }
  EXPECT_LT(core::Pose::translationDistance(last, truth), 0.03);

  // Global localisation on a map without a free cell fails clearly.
  core::OccupancyGrid walls(10, 10, 0.05);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) walls.setProbability(x, y, 0.99);
  auto wl = Localizer::create(walls);
  ASSERT_TRUE(wl.ok());
  auto g = wl->initializeGlobal();
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.message().find("no free cell"), std::string::npos) << g.message();
}

}  // namespace
}  // namespace bsvr::mapping
