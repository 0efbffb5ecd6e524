// Ground motion: AT2/series parsing and its errors, El Centro (real record), synthetic sine, integration.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

#include <glm/geometric.hpp>

#include "TestSupport.h"
#include "bsvr/hazards/GroundMotion.h"

namespace bsvr::hazards {
namespace {

std::filesystem::path writeFile(const std::string& name, const std::string& text) {
  const auto path = test::scratchDir() / name;
  std::ofstream(path) << text;
  return path;
}

const char* kHeader =
    "PEER NGA STRONG MOTION DATABASE RECORD\n"
    "TEST RECORD, 1/1/2000, STATION, 0\n"
    "ACCELERATION TIME SERIES IN UNITS OF G\n";

TEST(At2, ParsesBothHeaderForms) {
  const std::string values = "  .1000000E-01  -.2000000E-01   .3000000E-01\n  -.4000000E-01   .5000000E-01\n";
  for (const std::string line4 : {"NPTS=    5, DT=   .0050 SEC\n", "5    0.0050    NPTS, DT\n"}) {
    const auto path = writeFile("rec.at2", kHeader + line4 + values);
    auto rec = readAt2(path);
    ASSERT_TRUE(rec.ok()) << rec.message();
    EXPECT_DOUBLE_EQ(rec->dt, 0.005);
    ASSERT_EQ(rec->acceleration_mps2.size(), 5u);
    EXPECT_DOUBLE_EQ(rec->acceleration_mps2[0], 0.01 * kStandardGravity);  // values are in g
    EXPECT_DOUBLE_EQ(rec->acceleration_mps2[3], -0.04 * kStandardGravity);
    EXPECT_DOUBLE_EQ(rec->duration(), 0.02);
  }
}

void expectError(const core::Result<AccelerationRecord>& r, const std::vector<std::string>& parts) {
  ASSERT_FALSE(r.ok());
  for (const auto& p : parts) EXPECT_NE(r.message().find(p), std::string::npos) << r.message() << " lacks " << p;
}

TEST(At2, BadInputErrorsNameFileAndLine) {
  const std::string good = ".01 .02\n.03\n";
  expectError(readAt2(writeFile("short.at2", "one\ntwo\n")), {"short.at2", "line 3"});
  expectError(readAt2(writeFile("nohdr.at2", std::string(kHeader) + "no numbers here\n" + good)),
              {"nohdr.at2", "line 4", "NPTS"});
  expectError(readAt2(writeFile("count.at2", std::string(kHeader) + "NPTS= 4, DT= .01 SEC\n" + good)),
              {"count.at2", "NPTS=4", "3 values"});
  expectError(readAt2(writeFile("dt0.at2", std::string(kHeader) + "NPTS= 3, DT= 0.0 SEC\n" + good)),
              {"dt0.at2", "line 4", "DT"});
  expectError(readAt2(writeFile("dtneg.at2", std::string(kHeader) + "3 -0.01 NPTS, DT\n" + good)),
              {"dtneg.at2", "DT -0.01"});
  expectError(readAt2(writeFile("nan.at2", std::string(kHeader) + "NPTS= 3, DT= .01 SEC\n.01 .02\nnan\n")),
              {"nan.at2", "line 6", "not finite"});
  expectError(readAt2(writeFile("inf.at2", std::string(kHeader) + "NPTS= 3, DT= .01 SEC\n.01 inf\n.02\n")),
              {"inf.at2", "line 5", "not finite"});
  expectError(readAt2(writeFile("word.at2", std::string(kHeader) + "NPTS= 3, DT= .01 SEC\n.01 x1\n.02\n")),
              {"word.at2", "line 5", "x1"});
  expectError(readAt2(test::scratchDir() / "missing.at2"), {"missing.at2", "cannot open"});
}

TEST(Series, ParsesUnitsCommentsAndBlankLines) {
  const auto path = writeFile("s.txt", "# header comment\n1.5\n\n-2.0  # trailing\n  3\n");
  auto cm = readSeries(path, 0.01, "cmps2");
  ASSERT_TRUE(cm.ok()) << cm.message();
  ASSERT_EQ(cm->acceleration_mps2.size(), 3u);
  EXPECT_DOUBLE_EQ(cm->acceleration_mps2[1], -0.02);
  auto g = readSeries(path, 0.01, "g");
  ASSERT_TRUE(g.ok());
  EXPECT_DOUBLE_EQ(g->acceleration_mps2[2], 3.0 * kStandardGravity);
  expectError(readSeries(path, 0.0, "g"), {"s.txt", "dt 0"});
  expectError(readSeries(path, -1.0, "g"), {"dt -1"});
  expectError(readSeries(path, 0.01, "furlongs"), {"s.txt", "furlongs"});
  expectError(readSeries(writeFile("bad.txt", "1\n2\nNaN\n"), 0.01, "mps2"), {"bad.txt", "line 3", "not finite"});
  expectError(readSeries(writeFile("two.txt", "1\n2 3\n"), 0.01, "mps2"), {"two.txt", "line 2"});
  expectError(readSeries(writeFile("empty.txt", "# nothing\n\n"), 0.01, "mps2"), {"empty.txt", "no values"});
}

// El Centro 1940 NS (Imperial Valley), 2688 samples at 0.02 s in m/s².
TEST(ElCentro, PeakScalingAndBaselineCorrection) {
  BSVR_REQUIRE_EXTERNAL("ground-motion/elcentro-1940-ns.txt");
  auto rec = readSeries(test::externalDataDir() / "ground-motion/elcentro-1940-ns.txt", 0.02, "mps2");
  ASSERT_TRUE(rec.ok()) << rec.message();
  // 2689 values: the README's "2688" counts newlines, and the last value has none.
  EXPECT_EQ(rec->acceleration_mps2.size(), 2689u);
  EXPECT_NEAR(rec->peakAbs(), 3.417, 0.0005);  // the documented peak, 0.348 g

  // Unscaled and uncorrected, plain integration drifts: the record's end velocity/displacement are what the
  // correction has to remove (checks that the test below is not vacuous).
  GroundComponents comps;
  comps.horizontal1 = *rec;
  GroundMotionOptions raw;
  raw.baseline_correction = false;
  auto uncorrected = GroundMotion::create(comps, raw);
  ASSERT_TRUE(uncorrected.ok());
  const auto& rawEnd = uncorrected->samples().back();
  EXPECT_GT(std::abs(rawEnd.displacement.x), 0.05);

  GroundMotionOptions opt;
  opt.scale_to_pga_g = 0.5;
  opt.direction_deg = 90.0;
  opt.start_s = 1.0;
  auto gm = GroundMotion::create(comps, opt);
  ASSERT_TRUE(gm.ok()) << gm.message();
  EXPECT_NEAR(gm->pga(), 0.5 * kStandardGravity, 1e-9);
  EXPECT_NEAR(gm->duration(), 2688 * 0.02, 1e-9);
  EXPECT_DOUBLE_EQ(gm->endTime(), 1.0 + 2688 * 0.02);
  // The constrained fit makes the end state zero to rounding; "a few mm/s and mm" is the brief's bound.
  const GroundState end = gm->at(gm->endTime());
  EXPECT_LT(glm::length(end.velocity), 0.003);
  EXPECT_LT(glm::length(end.displacement), 0.003);
  // The correction stays small against the record: below 0.5 % of the (scaled) PGA at every sample (0.12 %
  // measured: the raw record ends at 0.026 m/s and 2.5 m, a drift a cubic of 6 mm/s² amplitude removes).
  EXPECT_LT(gm->maxBaselineCorrection(), 0.005 * gm->pga());
  // Direction 90°: horizontal 1 is along +y.
  double maxX = 0.0;
  for (const auto& s : gm->samples()) maxX = std::max(maxX, std::abs(s.acceleration.x));
  EXPECT_LT(maxX, 1e-9);
  // A real displacement remains (El Centro's peak ground displacement is of order 0.1–0.3 m after processing).
  EXPECT_GT(gm->peakHorizontalDisplacement(), 0.05);
  EXPECT_LT(gm->peakHorizontalDisplacement(), 1.0);
  // Zero before the start and after the end.
  EXPECT_EQ(glm::length(gm->at(0.5).acceleration), 0.0);
  EXPECT_EQ(glm::length(gm->at(gm->endTime() + 0.1).displacement), 0.0);
}

TEST(SineMotion, DisplacementAmplitudeMatchesTheory) {
  // 0.3 g at 2 Hz for 8 s: steady displacement amplitude A/(2πf)² = 18.6 mm.
  const double A = 0.3 * kStandardGravity, f = 2.0;
  auto rec = sineMotion(0.3, f, 8.0, 0.005);
  ASSERT_TRUE(rec.ok()) << rec.message();
  EXPECT_NEAR(rec->peakAbs(), A, 1e-3 * A);
  GroundComponents comps;
  comps.horizontal1 = *rec;
  auto gm = GroundMotion::create(comps);
  ASSERT_TRUE(gm.ok());
  // Peak-to-peak over the steady middle (2–6 s): the remaining drift after correction is a smooth polynomial;
  // 3 % covers it and the discretisation (dt = 1/100 period: trapezoid error ~ (ωdt)²/12 = 0.03 %).
  double dmin = 1e9, dmax = -1e9;
  for (double t = 2.0; t <= 6.0; t += 0.001) {
    const double d = gm->at(t).displacement.x;
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  const double expected = A / std::pow(2.0 * std::numbers::pi * f, 2);
  EXPECT_NEAR(0.5 * (dmax - dmin), expected, 0.03 * expected);
  const GroundState end = gm->at(gm->endTime());
  EXPECT_LT(std::abs(end.velocity.x), 1e-6);
  EXPECT_LT(std::abs(end.displacement.x), 1e-6);
  // Starts at rest.
  EXPECT_EQ(gm->at(0.0).velocity.x, 0.0);
  EXPECT_EQ(gm->at(0.0).displacement.x, 0.0);
}

TEST(SineMotion, BadArguments) {
  EXPECT_FALSE(sineMotion(0.3, 0.0, 5.0, 0.01).ok());
  EXPECT_FALSE(sineMotion(0.3, 2.0, -1.0, 0.01).ok());
  EXPECT_FALSE(sineMotion(0.3, 2.0, 5.0, 0.0).ok());
  EXPECT_FALSE(sineMotion(std::nan(""), 2.0, 5.0, 0.01).ok());
  auto coarse = sineMotion(0.3, 20.0, 5.0, 0.02);
  ASSERT_FALSE(coarse.ok());
  EXPECT_NE(coarse.message().find("too coarse"), std::string::npos);
}

TEST(SineSweep, FrequencyRisesAndEndsAtRest) {
  auto rec = sineSweep(0.2, 0.5, 5.0, 20.0, 0.005);
  ASSERT_TRUE(rec.ok()) << rec.message();
  // Zero crossings per second early vs late: ~2·f.
  auto crossings = [&](double t0, double t1) {
    int c = 0;
    const auto& a = rec->acceleration_mps2;
    for (size_t i = static_cast<size_t>(t0 / rec->dt); i < static_cast<size_t>(t1 / rec->dt); ++i)
      if ((a[i] < 0.0) != (a[i + 1] < 0.0)) ++c;
    return c;
  };
  // instantaneous f = 0.5 + 4.5 t/20: mean over [4,6] 1.45 Hz → ~5.8 crossings; over [16,18] 4.33 Hz → ~17.3
  EXPECT_NEAR(crossings(4.0, 6.0), 5.8, 1.5);
  EXPECT_NEAR(crossings(16.0, 18.0), 17.3, 1.5);
  GroundComponents comps;
  comps.horizontal1 = *rec;
  auto gm = GroundMotion::create(comps);
  ASSERT_TRUE(gm.ok());
  EXPECT_LT(glm::length(gm->at(gm->endTime()).displacement), 1e-6);
}

TEST(GroundMotion, ExactAtSamplesConsistentBetween) {
  auto rec = sineMotion(0.25, 1.5, 4.0, 0.01);
  ASSERT_TRUE(rec.ok());
  GroundComponents comps;
  comps.horizontal1 = *rec;
  comps.horizontal2 = *rec;
  comps.vertical = *rec;
  GroundMotionOptions opt;
  opt.start_s = 2.0;
  opt.direction_deg = 30.0;
  auto gm = GroundMotion::create(comps, opt);
  ASSERT_TRUE(gm.ok());
  const auto& samples = gm->samples();
  for (size_t i = 0; i < samples.size(); i += 37) {
    const GroundState s = gm->at(2.0 + static_cast<double>(i) * 0.01);
    EXPECT_EQ(s.acceleration, samples[i].acceleration) << i;
    EXPECT_EQ(s.velocity, samples[i].velocity) << i;
    EXPECT_EQ(s.displacement, samples[i].displacement) << i;
  }
  // Between samples: velocity is the derivative of displacement (central difference, h = 1e-5 s: error
  // h²·|d'''|/6 ~ 1e-10 relative), acceleration the derivative of velocity.
  for (double t = 2.003; t < 5.9; t += 0.0731) {
    const double h = 1e-5;
    const GroundState a = gm->at(t - h), b = gm->at(t + h), c = gm->at(t);
    EXPECT_NEAR((b.displacement.x - a.displacement.x) / (2 * h), c.velocity.x, 1e-6);
    EXPECT_NEAR((b.velocity.y - a.velocity.y) / (2 * h), c.acceleration.y, 1e-4);
  }
  // The horizontals at 30° and 120° combine to a vector at 75°; the vertical is along z.
  const GroundState s = samples[100];
  EXPECT_NEAR(std::atan2(s.acceleration.y, s.acceleration.x) * 180.0 / std::numbers::pi,
              s.acceleration.x > 0 ? 75.0 : -105.0, 1e-9);
  EXPECT_NEAR(gm->pga(), std::sqrt(2.0) * rec->peakAbs(), 0.01 * rec->peakAbs());
}

TEST(GroundMotion, BadInput) {
  GroundComponents none;
  auto r = GroundMotion::create(none);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("no component"), std::string::npos);
  auto a = sineMotion(0.1, 1.0, 3.0, 0.01);
  auto b = sineMotion(0.1, 1.0, 3.0, 0.02);
  ASSERT_TRUE(a.ok() && b.ok());
  GroundComponents mixed;
  mixed.horizontal1 = *a;
  mixed.vertical = *b;
  auto m = GroundMotion::create(mixed);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("vertical"), std::string::npos);
  GroundComponents vertOnly;
  vertOnly.vertical = *a;
  GroundMotionOptions scale;
  scale.scale_to_pga_g = 0.3;
  EXPECT_FALSE(GroundMotion::create(vertOnly, scale).ok());
  scale.scale_to_pga_g = -1.0;
  GroundComponents h;
  h.horizontal1 = *a;
  auto neg = GroundMotion::create(h, scale);
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.message().find("scale_to_pga_g"), std::string::npos);
  AccelerationRecord bad = *a;
  bad.acceleration_mps2[5] = std::nan("");
  h.horizontal1 = bad;
  EXPECT_FALSE(GroundMotion::create(h).ok());
}

}  // namespace
}  // namespace bsvr::hazards
