// RiMEA 3.0 verification tests (Richtlinie für Mikroskopische Entfluchtungsanalysen, 3.0.0, 2016)
// and empirical checks (Weidmann 1993 fundamental diagram; specific door flow ~1.3 persons/(m s)).
// Each test states the published criterion it checks; measured values are printed and recorded as
// test properties so that `crowd_tests --gtest_output=json` lists them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "CrowdTestUtil.h"
#include "bsvr/crowd/Crowd.h"

namespace bsvr::crowd {
namespace {

using test::agentsInBox;
using test::exactWallDistance;
using test::onePlan;

void report(const char* key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
  std::printf("[ RiMEA    ] %s = %.3f\n", key, value);
}

double weidmannSpeed(double rho) {
  return 1.34 * (1.0 - std::exp(-1.913 * (1.0 / rho - 1.0 / 5.4)));
}

// Test 1: one person in a 2 m x 40 m corridor, 1.33 m/s: must cover the 40 m in 26 s to 34 s.
TEST(Rimea, Test1StraightCorridorTravelTime) {
  auto crowd = Crowd::create(onePlan({{rectangle(0, 0, 40, 2), {}}}, {{"end", rectangle(40, 0, 40.5, 2)}}));
  ASSERT_TRUE(crowd) << crowd.message();
  ASSERT_TRUE(crowd->addAgents({{.id = "p", .position = {0.25, 1}, .speed = Distribution::fixed(1.33)}}));
  crowd->run(100);
  const double t = crowd->agent(0).exitTime;
  report("rimea1_travel_time_s", t);
  EXPECT_GE(t, 26.0);
  EXPECT_LE(t, 34.0);
}

// Test 4: fundamental diagram. RiMEA asks for the speed measured at densities 0.5 ... 6 persons/m²
// in a corridor to be compared with empirical data; here |v - v_Weidmann(rho)| <= 0.35 m/s for
// rho = 0.5, 1, 2, 3 persons/m² (measured in a 10 m section in the middle of a 100 m x 2 m corridor
// filled at that density, over 5 s before the release wave arrives).
TEST(Rimea, Test4FundamentalDiagramAgainstWeidmann) {
  for (double rho : {0.5, 1.0, 2.0, 3.0}) {
    auto crowd = Crowd::create(onePlan({{rectangle(0, 0, 100, 2), {}}}, {{"end", rectangle(100, 0, 100.5, 2)}}),
                               {.seed = 11});
    ASSERT_TRUE(crowd);
    const int n = static_cast<int>(rho * 80 * 2);
    auto agents = agentsInBox(n, 10, 0, 90, 2, "p", 3, 0.45);
    for (auto& a : agents) {
      a.position.y = std::clamp(a.position.y, 0.23, 1.77);
      a.speed = Distribution::fixed(1.34);
    }
    ASSERT_TRUE(crowd->addAgents(agents));
    double vsum = 0, count = 0, nsum = 0, samples = 0;
    for (int s = 0; s < 200; ++s) {
      crowd->step();
      if (s < 100) continue;
      int inside = 0;
      for (const auto& a : crowd->agents())
        if (a.position.x > 45 && a.position.x < 55) {
          vsum += glm::length(a.velocity);
          count += 1;
          ++inside;
        }
      nsum += inside;
      samples += 1;
    }
    const double density = nsum / samples / 20.0, v = vsum / count;
    report(("rimea4_speed_at_density_" + std::to_string(rho)).c_str(), v);
    report(("rimea4_measured_density_" + std::to_string(rho)).c_str(), density);
    EXPECT_NEAR(v, weidmannSpeed(density), 0.35) << "rho " << density;
  }
}

// Test 5: 10 persons with a pre-movement time uniform in 10 s ... 100 s each start moving at their
// own time, within that interval.
TEST(Rimea, Test5PremovementTimes) {
  auto crowd = Crowd::create(onePlan({{rectangle(0, 0, 8, 5), {}}}, {{"door", rectangle(8, 2, 8.5, 3)}}), {.seed = 5});
  ASSERT_TRUE(crowd);
  auto agents = agentsInBox(10, 0.5, 0.5, 7.5, 4.5, "p");
  for (auto& a : agents) a.premovement = Distribution::uniform(10, 100);
  ASSERT_TRUE(crowd->addAgents(agents));
  crowd->run(200);
  double lo = 1e9, hi = 0;
  for (const auto& a : crowd->agents()) {
    EXPECT_GE(a.premovement, 10.0);
    EXPECT_LE(a.premovement, 100.0);
    EXPECT_NEAR(a.movementStart, a.premovement, 0.051) << a.id;
    lo = std::min(lo, a.movementStart);
    hi = std::max(hi, a.movementStart);
    EXPECT_EQ(a.state, AgentState::Evacuated);
  }
  report("rimea5_first_start_s", lo);
  report("rimea5_last_start_s", hi);
  EXPECT_GT(hi - lo, 30.0);  // actually spread, not one common start
}

// Test 6: 20 persons walk around a left-hand corner of a 2 m wide corridor (two 10 m legs); they
// must pass the corner without passing through walls. Checked at every step against the exact
// polygon: no agent's disc (r = 0.2 m) ever overlaps a wall (agents within 0.25 m of the exit's
// opening are not measured against that opening).
TEST(Rimea, Test6CornerWithoutWallPenetration) {
  const Ring l = {{0, 0}, {12, 0}, {12, 12}, {10, 12}, {10, 2}, {0, 2}};
  auto plan = onePlan({{l, {}}}, {{"end", rectangle(10, 12, 12, 12.5)}}, "corner");
  auto crowd = Crowd::create(plan);
  ASSERT_TRUE(crowd) << crowd.message();
  ASSERT_TRUE(crowd->addAgents(agentsInBox(20, 0.3, 0.3, 6, 1.7, "p")));
  double minGap = 1e9;
  while (!crowd->done() && crowd->time() < 120) {
    crowd->step();
    for (const auto& a : crowd->agents())
      // The exit's side of the polygon is an opening, not a wall: agents stepping into it are skipped.
      if (a.state == AgentState::Moving && a.position.y < 11.75)
        minGap = std::min(minGap, exactWallDistance(plan.levels[0], a.position));
  }
  report("rimea6_min_wall_distance_m", minGap);
  EXPECT_TRUE(crowd->done());
  EXPECT_EQ(crowd->stats().evacuated, 20u);
  EXPECT_GE(minGap, 0.2 - 1e-9);
}

// Test 7: demographic speeds. Speeds assigned to a population of adults must follow the age-speed
// table (Weidmann): every drawn speed inside the band of its age; the population mean equals the band
// middle averaged over 20-80 years (here within 0.02 m/s over 2000 persons).
TEST(Rimea, Test7AgeSpeedDistribution) {
  const auto d = Distribution::rimeaAge(20, 80);
  double sum = 0, expected = 0, lo = 10, hi = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double v = sampleDistribution(d, 9, i);
    sum += v;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  for (int age = 20; age <= 80; ++age) {
    const auto r = rimeaAgeSpeedRange(age);
    expected += 0.5 * (r.min + r.max) / 61.0;
  }
  report("rimea7_mean_speed", sum / n);
  report("rimea7_expected_mean_speed", expected);
  EXPECT_NEAR(sum / n, expected, 0.02);
  EXPECT_GE(lo, rimeaAgeSpeedRange(80).min);
  EXPECT_LE(hi, rimeaAgeSpeedRange(20).max);
  EXPECT_GT(rimeaAgeSpeedRange(30).max, rimeaAgeSpeedRange(75).max);  // older is slower
}

double roomEvacuation(double timeGap, int n, std::vector<Exit> exits, double maxTime = 600, int threads = 2) {
  auto crowd = Crowd::create(onePlan({{rectangle(0, 0, 30, 20), {}}}, std::move(exits), "room30x20"),
                             {.timeGap = timeGap, .threads = threads, .seed = 9});
  EXPECT_TRUE(crowd) << crowd.message();
  if (!crowd) return -1;
  auto agents = agentsInBox(n, 1, 1, 29, 19, "p");
  for (auto& a : agents) a.speed = Distribution::weidmann();
  EXPECT_TRUE(crowd->addAgents(agents));
  const double t = crowd->run(maxTime);
  EXPECT_TRUE(crowd->done());
  return t;
}

// Test 8: parameter study. RiMEA requires the influence of the model parameters to be documented;
// here the evacuation time of 200 persons from a 30 m x 20 m room with two 1 m doors for time gaps
// T = 0.8, 1.0, 1.2 s — reported, and ordered (a longer time gap never speeds the evacuation up).
TEST(Rimea, Test8ParameterStudy) {
  std::vector<Exit> exits = {{"w", rectangle(-0.5, 9.5, 0, 10.5)}, {"e", rectangle(30, 9.5, 30.5, 10.5)}};
  double prev = 0;
  for (double T : {0.8, 1.0, 1.2}) {
    const double t = roomEvacuation(T, 200, exits);
    report(("rimea8_evacuation_time_T" + std::to_string(T)).c_str(), t);
    EXPECT_GE(t, prev * 0.98);
    prev = t;
  }
}

// Test 9: 1000 persons in a 30 m x 20 m room with four 1 m exits leave it; with two exits closed
// (those of one long side) the evacuation time roughly doubles (here 1.6 ... 2.4 times).
TEST(Rimea, Test9LargeRoomFourAndTwoExits) {
  std::vector<Exit> four = {{"s1", rectangle(4.5, -0.5, 5.5, 0)},
                            {"s2", rectangle(24.5, -0.5, 25.5, 0)},
                            {"n1", rectangle(4.5, 20, 5.5, 20.5)},
                            {"n2", rectangle(24.5, 20, 25.5, 20.5)}};
  std::vector<Exit> two = {four[2], four[3]};
  const double t4 = roomEvacuation(1.0, 1000, four);
  const double t2 = roomEvacuation(1.0, 1000, two);
  report("rimea9_time_4_exits_s", t4);
  report("rimea9_time_2_exits_s", t2);
  report("rimea9_ratio", t2 / t4);
  EXPECT_GT(t2 / t4, 1.6);
  EXPECT_LT(t2 / t4, 2.4);
}

// Test 10: exit assignment. Persons in a corridor with side rooms are assigned fixed exits; every
// person leaves through its assigned exit.
TEST(Rimea, Test10AssignedExits) {
  auto plan = onePlan({{rectangle(0, 0, 20, 2), {}}, {rectangle(2, 2, 6, 6), {}}, {rectangle(12, 2, 16, 6), {}}},
                      {{"main", rectangle(20, 0, 20.5, 2)}, {"left", rectangle(-0.5, 0, 0, 2)}}, "rooms");
  // The rooms touch the corridor along y = 2; the walkable raster joins them.
  auto crowd = Crowd::create(plan);
  ASSERT_TRUE(crowd) << crowd.message();
  std::vector<AgentDesc> agents;
  auto add = [&](const std::vector<AgentDesc>& box, const std::string& exit) {
    for (auto a : box) {
      a.exitChoice = ExitChoice::Fixed;
      a.exitId = exit;
      agents.push_back(a);
    }
  };
  add(agentsInBox(12, 2.5, 2.5, 5.5, 5.5, "r1-"), "main");
  add(agentsInBox(12, 12.5, 2.5, 15.5, 5.5, "r2-"), "left");
  ASSERT_TRUE(crowd->addAgents(agents));
  crowd->run(200);
  int ok = 0;
  for (const auto& a : crowd->agents()) {
    const int want = crowd->field().exitIndex(a.id.rfind("r1-", 0) == 0 ? "main" : "left");
    ok += a.exitUsed == want;
  }
  report("rimea10_assigned_exit_used", ok);
  EXPECT_EQ(ok, 24);
}

// Test 11: exit choice. 1000 persons in a 30 m x 20 m room, two exits at one end of the room (the
// nearer one for most persons): most persons take the nearest exit, some take the second one.
TEST(Rimea, Test11ExitChoice) {
  std::vector<Exit> exits = {{"near", rectangle(30, 16, 30.5, 17)}, {"far", rectangle(30, 3, 30.5, 4)}};
  auto crowd = Crowd::create(onePlan({{rectangle(0, 0, 30, 20), {}}}, exits, "choice"), {.seed = 3});
  ASSERT_TRUE(crowd);
  auto agents = agentsInBox(1000, 16, 11, 29, 19, "p");  // all nearer "near"
  ASSERT_TRUE(crowd->addAgents(agents));
  crowd->run(900);
  ASSERT_TRUE(crowd->done());
  int nearCount = 0, farCount = 0;
  for (const auto& a : crowd->agents()) (a.exitUsed == 0 ? nearCount : farCount)++;
  report("rimea11_nearest_exit_share", nearCount / 1000.0);
  EXPECT_GT(nearCount, 500);
  EXPECT_GT(farCount, 50);
}

// Test 12: bottleneck. 150 persons in a 10 m x 10 m room leave through a 1 m wide, 8 m long corridor
// into a second room with a 1 m exit: the jam forms in front of the corridor, not at the final exit.
TEST(Rimea, Test12JamAtTheBottleneck) {
  const Ring shape = {{0, 0}, {10, 0}, {10, 4.5}, {18, 4.5}, {18, 0}, {28, 0}, {28, 10}, {18, 10}, {18, 5.5}, {10, 5.5},
                      {10, 10}, {0, 10}};
  auto crowd = Crowd::create(onePlan({{shape, {}}}, {{"out", rectangle(28, 4.5, 28.5, 5.5)}}, "bottleneck"));
  ASSERT_TRUE(crowd) << crowd.message();
  ASSERT_TRUE(crowd->addAgents(agentsInBox(150, 0.5, 0.5, 8, 9.5, "p")));
  int maxBefore = 0, maxExit = 0;
  while (!crowd->done() && crowd->time() < 400) {
    crowd->step();
    int before = 0, atExit = 0;
    for (const auto& a : crowd->agents()) {
      if (a.state != AgentState::Moving) continue;
      if (glm::length(a.position - glm::dvec2(10, 5)) < 2.5 && a.position.x < 10) ++before;
      if (glm::length(a.position - glm::dvec2(28, 5)) < 2.5) ++atExit;
    }
    maxBefore = std::max(maxBefore, before);
    maxExit = std::max(maxExit, atExit);
  }
  report("rimea12_max_in_front_of_corridor", maxBefore);
  report("rimea12_max_in_front_of_exit", maxExit);
  EXPECT_TRUE(crowd->done());
  EXPECT_GT(maxBefore, 15);
  EXPECT_LT(maxExit, maxBefore / 3);
}

// Test 15: movement around a corner vs straight. The same group of 20 in a 2 m corridor of the
// same centre-line length (24 m) with and without a 90° corner: the times are comparable (ratio
// 0.9 ... 1.3) — the corner costs little and never blocks the flow.
TEST(Rimea, Test15CornerVersusStraight) {
  auto timeFor = [](FloorPlan plan) {
    auto crowd = Crowd::create(plan);
    EXPECT_TRUE(crowd) << crowd.message();
    EXPECT_TRUE(crowd->addAgents(agentsInBox(20, 0.3, 0.3, 5, 1.7, "p")));
    return crowd->run(200);
  };
  const double straight = timeFor(onePlan({{rectangle(0, 0, 24, 2), {}}}, {{"end", rectangle(24, 0, 24.5, 2)}}));
  const Ring l = {{0, 0}, {14, 0}, {14, 13}, {12, 13}, {12, 2}, {0, 2}};
  const double corner = timeFor(onePlan({{l, {}}}, {{"end", rectangle(12, 13, 14, 13.5)}}));
  report("rimea15_straight_s", straight);
  report("rimea15_corner_s", corner);
  EXPECT_GT(corner / straight, 0.9);
  EXPECT_LT(corner / straight, 1.3);
}

// Empirical door check: the specific flow through a 1 m door under high demand (200 persons queued
// in front of it) is about 1.3 persons/(m s); accepted band 1.0 ... 1.6 (measured between the 20th
// and the 180th person out).
TEST(Rimea, EmpiricalSpecificDoorFlow) {
  // The door is a 1 m wide, 1 m deep opening (frame and landing); people are out once through it.
  const Ring room = {{0, 0}, {10, 0}, {10, 4.5}, {11, 4.5}, {11, 5.5}, {10, 5.5}, {10, 10}, {0, 10}};
  auto crowd = Crowd::create(onePlan({{room, {}}}, {{"out", rectangle(11, 4.5, 11.5, 5.5)}}, "door"), {.seed = 2});
  ASSERT_TRUE(crowd);
  auto agents = agentsInBox(200, 2, 0.5, 9.5, 9.5, "p");
  for (auto& a : agents) a.speed = Distribution::weidmann();
  ASSERT_TRUE(crowd->addAgents(agents));
  crowd->run(600);
  ASSERT_TRUE(crowd->done());
  std::vector<double> t;
  for (const auto& e : crowd->exitEvents()) t.push_back(e.time);
  std::sort(t.begin(), t.end());
  const double flow = (180 - 20) / (t[179] - t[19]) / 1.0;
  report("door_specific_flow_per_m_s", flow);
  EXPECT_GT(flow, 1.0);
  EXPECT_LT(flow, 1.6);
}

}  // namespace
}  // namespace bsvr::crowd
