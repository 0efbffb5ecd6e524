#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

#include "FakePlatform.h"
#include "bsvr/mapping/capture/Navigation.h"

using namespace bsvr;

TEST(ClearanceMap, MatchesBruteForceDistanceToTheNearestNonFreeCell) {
  const core::OccupancyGrid g = test::twoRooms(0.1);
  const mapping::ClearanceMap map(g);
  for (int y = 0; y < g.height(); y += 3)
    for (int x = 0; x < g.width(); x += 5) {
      double best = 1e9;
      for (int v = -1; v <= g.height(); ++v)
        for (int u = -1; u <= g.width(); ++u) {
          const bool blocked = !g.contains(u, v) || g.state(u, v) != core::CellState::Free;
          if (blocked) best = std::min(best, std::hypot(u - x, v - y) * g.resolution());
        }
      if (g.state(x, y) != core::CellState::Free) best = 0.0;
      EXPECT_NEAR(map.at(x, y), best, 1e-5) << x << "," << y;
    }
}

TEST(PlanPath, GoesThroughTheDoorWithClearance) {
  const core::OccupancyGrid g = test::twoRooms();
  const mapping::ClearanceMap map(g);
  auto plan = mapping::planPath(map, {1.0, 1.0}, {8.5, 3.0}, 0.25);
  ASSERT_TRUE(plan) << plan.message();
  ASSERT_FALSE(plan->waypoints.empty());
  EXPECT_EQ(plan->waypoints.back(), glm::dvec2(8.5, 3.0));
  glm::dvec2 prev(1.0, 1.0);
  bool crossedDoor = false;
  for (const glm::dvec2& w : plan->waypoints) {
    EXPECT_TRUE(map.segmentClear(prev, w, 0.249));
    if ((prev.x < 6.0) != (w.x < 6.0)) {
      const double t = (6.0 - prev.x) / (w.x - prev.x);
      const double y = prev.y + t * (w.y - prev.y);
      // Clearance is measured between cell centres: the jamb cells' centres are at 1.475 and 2.525.
      EXPECT_GT(y, 1.475 + 0.25 - 0.03);
      EXPECT_LT(y, 2.525 - 0.25 + 0.03);
      crossedDoor = true;
    }
    prev = w;
  }
  EXPECT_TRUE(crossedDoor);
  // Never shorter than the straight line, and not much longer than the detour through the door.
  const double direct = glm::length(glm::dvec2(7.5, 2.0));
  EXPECT_GE(plan->length, direct - 1e-9);
  EXPECT_LT(plan->length, 1.15 * (glm::length(glm::dvec2(5.0, 1.0)) + glm::length(glm::dvec2(2.5, 1.0))));
}

TEST(PlanPath, ClearErrorsForBlockedStartGoalOrNoPath) {
  const core::OccupancyGrid g = test::twoRooms();
  const mapping::ClearanceMap map(g);
  auto wall = mapping::planPath(map, {6.0, 0.5}, {2.0, 2.0}, 0.25);
  ASSERT_FALSE(wall);
  EXPECT_NE(wall.message().find("start (6.00, 0.50)"), std::string::npos) << wall.message();
  auto outside = mapping::planPath(map, {1.0, 1.0}, {50.0, 2.0}, 0.25);
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.message().find("outside the map"), std::string::npos);
  // A 1 m door is impassable with 0.6 m clearance.
  auto narrow = mapping::planPath(map, {1.5, 2.0}, {8.0, 2.0}, 0.6);
  ASSERT_FALSE(narrow);
  EXPECT_NE(narrow.message().find("no path"), std::string::npos) << narrow.message();
}

TEST(Frontier, FindsTheUnknownAndStopsWhenAllIsKnown) {
  core::OccupancyGrid g = test::twoRooms();
  // Make the second room unknown: the frontier is the door.
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x)
      if (g.cellCentre(x, y).x > 6.05 && g.cellCentre(x, y).x < 9.95 && g.cellCentre(x, y).y > 0.05 &&
          g.cellCentre(x, y).y < 3.95)
        g.setProbability(x, y, 0.5);
  auto goal = mapping::nearestFrontier(mapping::ClearanceMap(g), {1.0, 1.0}, {});
  ASSERT_TRUE(goal.has_value());
  // A spot that sees the door (the frontier) from within viewRadius, on the robot's side.
  const mapping::FrontierOptions o;
  const double toDoor = glm::length(goal->position - glm::dvec2(6.0, std::clamp(goal->position.y, 1.5, 2.5)));
  EXPECT_LE(toDoor, o.viewRadius + 0.05) << goal->position.x << "," << goal->position.y;
  EXPECT_LT(goal->position.x, 6.0);
  EXPECT_GT(goal->pathLength, 4.0);
  EXPECT_FALSE(mapping::nearestFrontier(mapping::ClearanceMap(test::twoRooms()), {1.0, 1.0}, {}).has_value());
}

TEST(FollowStep, ReachesATargetUnderTheLimits) {
  core::Pose pose = core::Pose::fromXYYaw(0, 0, 0);
  mapping::FollowerOptions o;
  const glm::dvec2 target(-1.0, 2.0);  // behind and to the left: must turn first
  int steps = 0;
  for (; steps < 2000; ++steps) {
    const mapping::DriveCommand c = mapping::followStep(pose, target, o);
    if (c.arrived) break;
    EXPECT_LE(std::abs(c.v), o.maxSpeed + 1e-12);
    EXPECT_LE(std::abs(c.omega), o.maxTurnRate + 1e-12);
    pose = pose * core::Pose::fromXYYaw(c.v / 30.0, 0.0, c.omega / 30.0);
  }
  EXPECT_LT(steps, 2000);
  EXPECT_LT(glm::length(glm::dvec2(pose.translation()) - target), o.arriveTolerance + 1e-9);
}
