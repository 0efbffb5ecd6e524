#include <gtest/gtest.h>

#include <glm/gtc/constants.hpp>

#include <fstream>

#include "TestModels.h"
#include "TestSupport.h"
#include "bsvr/scene/Scene.h"

namespace bsvr {
namespace {
namespace fs = std::filesystem;

struct Fixture {
  fs::path dir;
  scene::TargetsFile targets;
};

Fixture makeTargets() {
  Fixture f;
  f.dir = test::scratchDir();
  fs::create_directories(f.dir / "models");
  EXPECT_TRUE(io::writeGltf(test::boxModel({0, 0, 0}, {0.4f, 0.4f, 0.9f}), f.dir / "models/chair.glb").ok());
  EXPECT_TRUE(io::writeGltf(test::boxModel({-0.6f, -0.4f, 0}, {0.6f, 0.4f, 0.75f}), f.dir / "models/table.glb").ok());
  std::ofstream(f.dir / "targets.json") << R"({"version":1,"targets":[
      {"markers":[1,3],"name":"chair","model":"models/chair.glb","mass_kg":6,"friction":0.4,"combustible":true},
      {"marker":2,"name":"table","model":"models/table.glb","density_kg_m3":100,"material":"steel"}]})";
  auto t = scene::readTargets(f.dir / "targets.json");
  EXPECT_TRUE(t.ok()) << t.message();
  if (t) f.targets = *t;
  return f;
}

// A marker lying on the floor: its z axis up, its x axis at `yaw`.
core::Pose floorMarker(double x, double y, double yaw) { return core::Pose::fromXYYaw(x, y, yaw, 0.001); }

TEST(Scene, PlacesEachKnownMarkerAndReportsTheRest) {
  Fixture f = makeTargets();
  std::vector<scene::DetectedMarker> detected = {
      {3, floorMarker(2.0, 1.0, glm::radians(30.0)), "panorama", 4},
      {2, floorMarker(5.0, -1.0, glm::radians(-90.0)), "rgbd", 2},
      {17, floorMarker(0.0, 0.0, 0.0), "panorama", 1},
  };
  scene::PlacementReport report;
  auto s = scene::placeTargets(f.dir / "map", detected, f.targets, report);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(s->targets.size(), 2u);
  EXPECT_EQ(report.placed, 2u);
  EXPECT_EQ(report.unknownIds, std::vector<int>{17});
  EXPECT_EQ(report.notDetected, std::vector<int>{1});
  ASSERT_EQ(report.warnings.size(), 2u);
  EXPECT_NE(report.warnings[0].find("17"), std::string::npos);

  const scene::PlacedTarget& table = s->targets[0];  // sorted by marker id
  EXPECT_EQ(table.id, "table_2");
  EXPECT_EQ(table.source, "rgbd");
  EXPECT_NEAR(table.pose.translation().x, 5.0, 1e-12);
  EXPECT_NEAR(scene::markerYaw(table.pose), glm::radians(-90.0), 1e-12);
  EXPECT_NEAR(table.massKg, 100.0 * 1.2 * 0.8 * 0.75, 1e-4);  // density x closed volume (float vertices)
  EXPECT_NEAR(table.size.z, 0.75, 1e-6);
  const scene::PlacedTarget& chair = s->targets[1];
  EXPECT_EQ(chair.id, "chair_3");
  EXPECT_DOUBLE_EQ(chair.massKg, 6.0);
  EXPECT_EQ(chair.spec.markers, std::vector<int>{3});
}

TEST(Scene, ATiltedMarkerStillGivesAnUprightTargetWithItsYaw) {
  Fixture f = makeTargets();
  // Marker pitched 5 deg (a bad detection or a rug): the target stands upright, yaw from the x axis.
  const core::Pose tilted = floorMarker(1, 2, glm::radians(45.0)) *
                            core::Pose::fromEulerZYX(0.0, glm::radians(5.0), 0.0, glm::dvec3(0.0));
  scene::PlacementReport report;
  auto s = scene::placeTargets(f.dir / "map", {{1, tilted, "panorama", 1}}, f.targets, report);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(s->targets.size(), 1u);
  const glm::dvec3 up = s->targets[0].pose.rotation() * glm::dvec3(0, 0, 1);
  EXPECT_NEAR(up.z, 1.0, 1e-12);
  EXPECT_NEAR(scene::markerYaw(s->targets[0].pose), glm::radians(45.0), 1e-9);
}

TEST(Scene, RoundTripsThroughSceneJsonWithRelativePaths) {
  Fixture f = makeTargets();
  scene::PlacementReport report;
  auto s = scene::placeTargets(f.dir / "map", {{1, floorMarker(2.5, 3.5, 0.7), "panorama", 3}}, f.targets, report);
  ASSERT_TRUE(s.ok());
  const fs::path file = f.dir / "out/scene.json";
  ASSERT_TRUE(scene::writeScene(*s, file).ok());
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("\"../models/chair.glb\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"map\": \"../map\""), std::string::npos) << text;
  auto back = scene::readScene(file);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->targets.size(), 1u);
  const auto& a = s->targets[0];
  const auto& b = back->targets[0];
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(fs::weakly_canonical(b.spec.model), fs::weakly_canonical(a.spec.model));
  EXPECT_EQ(fs::weakly_canonical(back->mapDir), fs::weakly_canonical(s->mapDir));
  EXPECT_LT(core::Pose::translationDistance(a.pose, b.pose), 1e-9);
  EXPECT_LT(core::Pose::rotationAngle(a.pose, b.pose), 1e-9);
  EXPECT_DOUBLE_EQ(b.massKg, a.massKg);
  EXPECT_DOUBLE_EQ(b.spec.physics.friction, 0.4);
  EXPECT_TRUE(b.spec.physics.combustible);
  EXPECT_EQ(b.observations, 3);
}

TEST(Scene, BadSceneFilesNameTheField) {
  Fixture f = makeTargets();
  struct Case {
    std::string json, expected;
  };
  const std::vector<Case> cases = {
      {R"({"version":1,"map":"map","targets":[{"id":"a","model":"models/nope.glb","position":[0,0,0],"yaw_deg":0}]})",
       "targets[0].model: no such file"},
      {R"({"version":1,"map":"map","targets":[{"id":"a","model":"models/chair.glb","position":[0,0],"yaw_deg":0}]})",
       "targets[0].position"},
      {R"({"version":1,"map":"map","targets":[{"id":"a","model":"models/chair.glb","position":[0,0,0]}]})",
       "targets[0].yaw_deg"},
      {R"({"version":1,"map":"map","targets":[{"id":"a","model":"models/chair.glb","position":[0,0,0],"yaw_deg":0},
                                               {"id":"a","model":"models/chair.glb","position":[0,0,0],"yaw_deg":0}]})",
       "repeated id"},
      {R"({"version":1,"targets":[]})", "map"},
      {R"({"version":1,"map":"map","targets":[] )", "not valid JSON"},
  };
  for (const Case& c : cases) {
    std::ofstream(f.dir / "scene.json") << c.json;
    auto s = scene::readScene(f.dir / "scene.json");
    ASSERT_FALSE(s.ok()) << c.json;
    EXPECT_NE(s.message().find(c.expected), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("scene.json"), std::string::npos) << s.message();
  }
}

TEST(Scene, NonFiniteOrDuplicateMarkersAreErrors) {
  Fixture f = makeTargets();
  scene::PlacementReport report;
  core::Pose bad = floorMarker(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  auto a = scene::placeTargets(f.dir / "map", {{1, bad, "panorama", 1}}, f.targets, report);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find("marker 1"), std::string::npos);
  auto b = scene::placeTargets(f.dir / "map", {{1, floorMarker(0, 0, 0)}, {1, floorMarker(1, 0, 0)}}, f.targets, report);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("twice"), std::string::npos);
}

}  // namespace
}  // namespace bsvr
