// mapping/eval: ATE/RPE against cases whose answer is known in closed form, association with gaps and
// offsets, bad input, and the TUM freiburg1_rpy ground truth.
#include <gtest/gtest.h>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/quaternion.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>

#include "TestSupport.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/eval/TrajectoryEval.h"

namespace fs = std::filesystem;
using bsvr::core::Pose;
using bsvr::io::TumPose;
using namespace bsvr::mapping;

namespace {

// A non-planar, non-collinear path (so the rigid alignment is unique) with turning orientation.
std::vector<TumPose> curvedPath(std::size_t n, double hz, double t0 = 1000.0) {
  std::vector<TumPose> out;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / hz;
    const glm::dvec3 p(2.0 * std::cos(0.3 * t), 1.5 * std::sin(0.5 * t), 1.2 + 0.4 * std::sin(0.7 * t));
    out.push_back({t0 + t, Pose::fromEulerZYX(0.3 * t, 0.1 * std::sin(t), 0.05 * t, p)});
  }
  return out;
}

glm::dvec3 pos(const TumPose& p) { return p.pose.translation(); }

}  // namespace

TEST(ErrorStats, MatchesNumpyConventions) {
  const ErrorStats s = computeErrorStats({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // mean of the middle two
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4.0));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std (numpy default)
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(computeErrorStats({3.0, 1.0, 2.0}).median, 2.0);
}

// Estimate = M (g_i + n_i): the noise is made zero-mean and torque-free about the centroid
// (sum n_i = 0, sum (g_i - c) x n_i = 0). Then the cross-covariance of the Procrustes problem is
// symmetric positive definite, so M^-1 is exactly the optimal alignment and the ATE is exactly
// RMS|n_i| (to rounding), not merely bounded by it.
TEST(Ate, RigidMotionPlusKnownNoise) {
  const auto gt = curvedPath(600, 30.0);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<glm::dvec3> n(gt.size());
  glm::dvec3 c(0.0), mean(0.0);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    n[i] = {noise(rng), noise(rng), noise(rng)};
    c += pos(gt[i]);
    mean += n[i];
  }
  c /= static_cast<double>(gt.size());
  mean /= static_cast<double>(gt.size());
  glm::dmat3 inertia(0.0);
  glm::dvec3 torque(0.0);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    n[i] -= mean;
    const glm::dvec3 r = pos(gt[i]) - c;
    inertia += glm::dot(r, r) * glm::dmat3(1.0) - glm::outerProduct(r, r);
    torque += glm::cross(r, n[i]);
  }
  const glm::dvec3 omega = glm::inverse(inertia) * torque;
  double sum2 = 0.0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    n[i] -= glm::cross(omega, pos(gt[i]) - c);
    sum2 += glm::dot(n[i], n[i]);
  }
  const double noiseRms = std::sqrt(sum2 / static_cast<double>(gt.size()));

  const Pose M = Pose::fromEulerZYX(1.1, -0.4, 0.25, {5.0, -3.0, 0.7});
  std::vector<TumPose> est;
  for (std::size_t i = 0; i < gt.size(); ++i)
    est.push_back({gt[i].timestamp, M * Pose(gt[i].pose.rotation(), pos(gt[i]) + n[i])});

  auto r = evaluateAte(est, gt);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->pairs, gt.size());
  EXPECT_NEAR(r->translation.rmse, noiseRms, 1e-9 * noiseRms + 1e-12);
  EXPECT_GT(noiseRms, 0.015);  // sqrt(3) * 0.01 nominal: the test is not trivially zero
  EXPECT_DOUBLE_EQ(r->scale, 1.0);
  const Pose Minv = M.inverse();
  EXPECT_LT(Pose::translationDistance(r->alignment, Minv), 1e-9);
  EXPECT_LT(Pose::rotationAngle(r->alignment, Minv), 1e-9);
  // Unaligned, the error is the displacement by M: metres, far above the noise.
  ASSERT_TRUE(r->hasUnaligned);
  EXPECT_GT(r->unaligned.rmse, 1.0);
  EXPECT_EQ(r->errors.size(), r->pairs);
}

TEST(Ate, SimilarityAlignmentRecoversScale) {
  const auto gt = curvedPath(300, 30.0);
  const Pose M = Pose::fromEulerZYX(-0.7, 0.2, 0.1, {1.0, 2.0, -0.5});
  const double s = 0.37;  // monocular estimates come in an arbitrary scale
  std::vector<TumPose> est;
  for (const auto& g : gt) est.push_back({g.timestamp, Pose(g.pose.rotation(), s * M.apply(pos(g)))});
  TrajectoryEvalOptions o;
  o.withScale = true;
  auto sim = evaluateAte(est, gt, o);
  ASSERT_TRUE(sim) << sim.message();
  EXPECT_NEAR(sim->scale, 1.0 / s, 1e-9);
  EXPECT_LT(sim->translation.rmse, 1e-9);
  EXPECT_LT(Pose::rotationAngle(sim->alignment, M.inverse()), 1e-9);
  // Without scale the shrunken path cannot be laid onto the truth.
  auto rigid = evaluateAte(est, gt);
  ASSERT_TRUE(rigid) << rigid.message();
  EXPECT_GT(rigid->translation.rmse, 0.3);
}

TEST(Ate, ConstantOffsetIsZeroAlignedAndTheOffsetUnaligned) {
  const auto gt = curvedPath(200, 30.0);
  const glm::dvec3 off(0.3, -0.2, 0.1);
  std::vector<TumPose> est;
  for (const auto& g : gt) est.push_back({g.timestamp, Pose(g.pose.rotation(), pos(g) + off)});
  auto r = evaluateAte(est, gt);
  ASSERT_TRUE(r) << r.message();
  EXPECT_LT(r->translation.rmse, 1e-12);
  EXPECT_LT(r->translation.max, 1e-12);
  EXPECT_LT(glm::length(r->alignment.translation() + off), 1e-12);
  ASSERT_TRUE(r->hasUnaligned);
  const double L = glm::length(off);
  EXPECT_NEAR(r->unaligned.rmse, L, 1e-12);
  EXPECT_NEAR(r->unaligned.min, L, 1e-12);
  EXPECT_NEAR(r->unaligned.max, L, 1e-12);
  EXPECT_LT(r->unaligned.std, 1e-12);

  TrajectoryEvalOptions noAlign;
  noAlign.align = false;
  auto u = evaluateAte(est, gt, noAlign);
  ASSERT_TRUE(u) << u.message();
  EXPECT_FALSE(u->aligned);
  EXPECT_NEAR(u->translation.rmse, L, 1e-12);
}

// Translational drift: identity orientations, the estimate moves v + d per frame where the truth moves
// v. Over m frames the relative error is exactly m |d|.
TEST(Rpe, KnownTranslationalDriftPerSecondAndPerFrame) {
  const glm::dvec3 v(0.05, 0.01, 0.0), d(0.002, -0.001, 0.0005);
  std::vector<TumPose> gt, est;
  for (int k = 0; k <= 200; ++k) {  // 10 Hz, 20 s
    const double t = 500.0 + 0.1 * k;
    gt.push_back({t, Pose({1, 0, 0, 0}, static_cast<double>(k) * v)});
    est.push_back({t, Pose({1, 0, 0, 0}, static_cast<double>(k) * (v + d))});
  }
  auto s = evaluateRpe(est, gt);  // 1 s = 10 frames
  ASSERT_TRUE(s) << s.message();
  // i = 0..189 pair with j = i + 10; j = 200 (the last pose) is dropped as evaluate_rpe.py does.
  EXPECT_EQ(s->pairs, 190u);
  EXPECT_NEAR(s->translation.rmse, 10.0 * glm::length(d), 1e-9);
  EXPECT_NEAR(s->translation.min, 10.0 * glm::length(d), 1e-9);
  EXPECT_NEAR(s->translation.max, 10.0 * glm::length(d), 1e-9);
  EXPECT_LT(s->rotationDeg.max, 1e-9);

  TrajectoryEvalOptions perFrame;
  perFrame.rpeDelta = 1.0;
  perFrame.rpeDeltaUnit = RpeDeltaUnit::Frames;
  auto f = evaluateRpe(est, gt, perFrame);
  ASSERT_TRUE(f) << f.message();
  EXPECT_EQ(f->pairs, 199u);
  EXPECT_NEAR(f->translation.mean, glm::length(d), 1e-9);
  EXPECT_NEAR(f->translation.max, glm::length(d), 1e-9);
}

// Rotational drift about a fixed axis: truth turns a per frame, the estimate a + b; the relative error
// over m frames is a rotation by m b and no translation.
TEST(Rpe, KnownRotationalDrift) {
  const double a = 0.02, b = 0.001;
  const glm::dvec3 axis = glm::normalize(glm::dvec3(0.2, 0.3, 1.0));
  std::vector<TumPose> gt, est;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.05 * k;  // 20 Hz, 5 s
    gt.push_back({t, Pose(glm::angleAxis(k * a, axis), {0, 0, 0})});
    est.push_back({t, Pose(glm::angleAxis(k * (a + b), axis), {0, 0, 0})});
  }
  auto r = evaluateRpe(est, gt);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->pairs, 80u);  // i = 0..79 (j = i + 20 < 100)
  const double expectDeg = 20.0 * b * 180.0 / std::numbers::pi;
  EXPECT_NEAR(r->rotationDeg.rmse, expectDeg, 1e-7);
  EXPECT_NEAR(r->rotationDeg.max, expectDeg, 1e-7);
  EXPECT_LT(r->translation.max, 1e-12);
}

// Ground truth at 100 Hz with a 0.5 s hole; the estimate at 30 Hz on a clock 100 s behind. The truth
// is linear in time, so interpolated ground truth is exact and nearest association is off by at most
// speed * 5 ms.
TEST(Association, GapsAndOffsets) {
  const glm::dvec3 vel(0.4, -0.3, 0.1);
  auto truth = [&](double t) { return Pose(glm::angleAxis(0.1 * t, glm::dvec3(0, 0, 1)), (t - 2000.0) * vel); };
  std::vector<TumPose> gt, est;
  for (int k = 0; k <= 400; ++k) {  // 2000.00 .. 2004.00
    const double t = 2000.0 + 0.01 * k;
    if (t > 2001.0 + 1e-9 && t < 2001.5 - 1e-9) continue;
    gt.push_back({t, truth(t)});
  }
  std::vector<double> gtTimes;
  for (const auto& g : gt) gtTimes.push_back(g.timestamp);
  for (int k = 0; k < 130; ++k) {  // 30 Hz from 1899.9: starts before and ends after the truth
    const double t = 1899.9 + k / 30.0;
    est.push_back({t, truth(t + 100.0)});
  }
  // Expected partners by brute force: some truth sample within 0.02 s of t + offset.
  std::size_t expected = 0;
  for (const auto& e : est) {
    bool any = false;
    for (double g : gtTimes) any = any || std::abs(g - (e.timestamp + 100.0)) < 0.02;
    expected += any;
  }
  ASSERT_GT(expected, 90u);
  ASSERT_LT(expected, est.size() - 10);  // the hole and the ends do drop poses

  // Without the offset nothing overlaps.
  auto none = evaluateAte(est, gt);
  ASSERT_FALSE(none);
  EXPECT_NE(none.message().find("0 pose pair(s)"), std::string::npos) << none.message();

  TrajectoryEvalOptions o;
  o.offset = 100.0;
  o.align = false;
  auto nearest = evaluateAte(est, gt, o);
  ASSERT_TRUE(nearest) << nearest.message();
  EXPECT_EQ(nearest->pairs, expected);
  for (const auto& [ei, gi] : nearest->matches)
    EXPECT_LT(std::abs(gt[gi].timestamp - (est[ei].timestamp + 100.0)), 0.02);
  const double speed = glm::length(vel);
  EXPECT_LE(nearest->translation.max, speed * 0.02 + 1e-9);
  EXPECT_GT(nearest->translation.max, 0.0);  // 30 Hz never lands on the 100 Hz grid exactly everywhere

  o.association = GroundTruthAssociation::Interpolate;
  auto interp = evaluateAte(est, gt, o);
  ASSERT_TRUE(interp) << interp.message();
  EXPECT_EQ(interp->pairs, expected);
  // Inside the 10 ms spacing the linear truth is interpolated exactly; only the hole's edges (nearest
  // within 20 ms) keep an error.
  EXPECT_LT(interp->translation.median, 1e-9);
  EXPECT_LT(interp->translation.rmse, nearest->translation.rmse);
}

TEST(BadInput, MessagesNameTheProblem) {
  const auto gt = curvedPath(50, 30.0);
  auto empty = evaluateAte({}, gt);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.message().find("estimated trajectory is empty"), std::string::npos) << empty.message();

  auto nanEst = gt;
  nanEst[2].pose.setTranslation({std::nan(""), 0.0, 0.0});
  auto nan = evaluateAte(nanEst, gt);
  ASSERT_FALSE(nan);
  EXPECT_NE(nan.message().find("pose 2"), std::string::npos) << nan.message();
  EXPECT_NE(nan.message().find("non-finite"), std::string::npos) << nan.message();
  auto nanRpe = evaluateRpe(gt, nanEst);
  ASSERT_FALSE(nanRpe);
  EXPECT_NE(nanRpe.message().find("ground-truth trajectory: pose 2"), std::string::npos) << nanRpe.message();

  const std::vector<TumPose> two(gt.begin(), gt.begin() + 2);
  auto few = evaluateAte(two, gt);
  ASSERT_FALSE(few);
  EXPECT_NE(few.message().find("2 pose pair(s)"), std::string::npos) << few.message();
  EXPECT_NE(few.message().find("at least 3"), std::string::npos) << few.message();

  auto dup = gt;
  dup[5].timestamp = dup[4].timestamp;
  auto d = evaluateAte(dup, gt);
  ASSERT_FALSE(d);
  EXPECT_NE(d.message().find("share timestamp"), std::string::npos) << d.message();

  // A motionless estimate: rigid alignment is fine, a scale is undefined.
  std::vector<TumPose> still;
  for (const auto& g : gt) still.push_back({g.timestamp, gt[0].pose});
  TrajectoryEvalOptions sc;
  sc.withScale = true;
  auto noScale = evaluateAte(still, gt, sc);
  ASSERT_FALSE(noScale);
  EXPECT_NE(noScale.message().find("coincide"), std::string::npos) << noScale.message();
  EXPECT_TRUE(evaluateAte(still, gt));

  // RPE over a delta longer than the trajectory.
  TrajectoryEvalOptions longDelta;
  longDelta.rpeDelta = 100.0;
  auto rpe = evaluateRpe(gt, gt, longDelta);
  ASSERT_FALSE(rpe);
  EXPECT_NE(rpe.message().find("no pose pair 100 s apart"), std::string::npos) << rpe.message();

  // Files: a malformed line is reported with the file and its line; a missing file by name.
  const fs::path dir = bsvr::test::scratchDir();
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "gt.txt", gt));
  {
    std::ofstream f(dir / "bad.txt");
    f << "# timestamp tx ty tz qx qy qz qw\n1000.0 0 0 0 0 0 0 1\n1000.1 0 0 zero 0 0 0 1\n";
  }
  auto bad = evaluateTrajectoryFiles(dir / "bad.txt", dir / "gt.txt");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("bad.txt"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("line 3"), std::string::npos) << bad.message();
  auto missing = evaluateTrajectoryFiles(dir / "gt.txt", dir / "nope.txt");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("nope.txt"), std::string::npos) << missing.message();
  // Association failures through the file API name both files.
  std::vector<TumPose> later = gt;
  for (auto& p : later) p.timestamp += 50.0;
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "later.txt", later));
  auto apart = evaluateTrajectoryFiles(dir / "later.txt", dir / "gt.txt");
  ASSERT_FALSE(apart);
  EXPECT_NE(apart.message().find("later.txt against"), std::string::npos) << apart.message();
  EXPECT_NE(apart.message().find("gt.txt"), std::string::npos) << apart.message();
}

TEST(Json, CarriesTheFigures) {
  const auto gt = curvedPath(120, 30.0);
  const fs::path dir = bsvr::test::scratchDir();
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "gt.txt", gt));
  auto r = evaluateTrajectoryFiles(dir / "gt.txt", dir / "gt.txt");
  ASSERT_TRUE(r) << r.message();
  const std::string j = toJson(*r);
  for (const char* key : {"\"ate\"", "\"rpe\"", "\"translational_error\"", "\"rotational_error\"", "\"rmse\"",
                          "\"alignment\"", "\"unaligned_translational_error\"", "\"pairs\": 120"})
    EXPECT_NE(j.find(key), std::string::npos) << key << " in " << j;
}

TEST(TumFreiburg1Rpy, GroundTruthAgainstItselfAndAMotionlessCamera) {
  BSVR_REQUIRE_EXTERNAL("tum/rgbd_dataset_freiburg1_rpy/groundtruth.txt");
  const fs::path dir = bsvr::test::externalDataDir() / "tum/rgbd_dataset_freiburg1_rpy";
  auto self = evaluateTrajectoryFiles(dir / "groundtruth.txt", dir / "groundtruth.txt");
  ASSERT_TRUE(self) << self.message();
  EXPECT_GT(self->ate.pairs, 400u);
  EXPECT_LT(self->ate.translation.rmse, 1e-9);
  EXPECT_LT(self->rpe.translation.max, 1e-9);
  EXPECT_LT(self->rpe.rotationDeg.max, 1e-6);

  auto gt = bsvr::io::readTumTrajectory(dir / "groundtruth.txt");
  ASSERT_TRUE(gt) << gt.message();
  auto rgb = bsvr::io::readTumList(dir / "rgb.txt");
  ASSERT_TRUE(rgb) << rgb.message();
  std::vector<TumPose> still;
  for (const auto& e : *rgb) still.push_back({e.timestamp, gt->front().pose});
  auto r = evaluateAte(still, *gt);
  ASSERT_TRUE(r) << r.message();
  EXPECT_GE(r->pairs, rgb->size() - 2);
  // For a motionless estimate the optimal alignment puts it at the centroid of the associated truth,
  // so the ATE is the truth's RMS spread about that centroid: computed here independently.
  glm::dvec3 c(0.0);
  for (const auto& [ei, gi] : r->matches) c += pos((*gt)[gi]);
  c /= static_cast<double>(r->pairs);
  double s2 = 0.0;
  for (const auto& [ei, gi] : r->matches) s2 += glm::dot(pos((*gt)[gi]) - c, pos((*gt)[gi]) - c);
  const double spread = std::sqrt(s2 / static_cast<double>(r->pairs));
  std::printf("freiburg1_rpy motionless camera: ATE RMSE %.5f m over %zu pairs (spread %.5f m)\n",
              r->translation.rmse, r->pairs, spread);
  EXPECT_NEAR(r->translation.rmse, spread, 1e-9);
  // PEERS.md quotes "about 0.037 m" (two significant figures): within its rounding half-unit.
  EXPECT_NEAR(r->translation.rmse, 0.037, 0.0005);
}
