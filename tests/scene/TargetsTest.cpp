#include <gtest/gtest.h>

#include <fstream>

#include "TestModels.h"
#include "TestSupport.h"
#include "bsvr/scene/TargetModel.h"
#include "bsvr/scene/Targets.h"

namespace bsvr {
namespace {
namespace fs = std::filesystem;

fs::path writeBox(const fs::path& dir, const std::string& name, glm::vec3 lo, glm::vec3 hi) {
  const fs::path p = dir / name;
  EXPECT_TRUE(io::writeGltf(test::boxModel(lo, hi), p).ok());
  return p;
}

core::Result<scene::TargetsFile> parse(const std::string& text, const fs::path& dir) {
  return scene::parseTargets(text, dir / "targets.json", dir);
}

TEST(Targets, ParsesEveryFieldAndResolvesModelPaths) {
  const fs::path dir = test::scratchDir();
  writeBox(dir, "crate.glb", {0, 0, 0}, {1, 1, 1});
  auto t = parse(R"({"version":1,"dictionary":"DICT_4X4_50","marker_size_m":0.15,"targets":[
      {"markers":[4,2],"name":"crate","model":"crate.glb","units":"cm","scale":2,"up_axis":"y","origin":"model",
       "yaw_offset_deg":90,"density_kg_m3":700,"friction":0.6,"restitution":0.3,"combustible":true,"material":"wood"},
      {"marker":9,"model":"crate.glb","mass_kg":12}]})",
                 dir);
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(t->dictionary, "DICT_4X4_50");
  EXPECT_DOUBLE_EQ(*t->markerSizeM, 0.15);
  ASSERT_EQ(t->targets.size(), 2u);
  const scene::TargetSpec& a = t->targets[0];
  EXPECT_EQ(a.markers, (std::vector<int>{4, 2}));
  EXPECT_EQ(a.model, dir / "crate.glb");
  EXPECT_EQ(a.units, "cm");
  EXPECT_EQ(a.upAxis, 'y');
  EXPECT_FALSE(a.baseCentreOrigin);
  EXPECT_DOUBLE_EQ(a.yawOffsetDeg, 90.0);
  EXPECT_DOUBLE_EQ(*a.physics.densityKgM3, 700.0);
  EXPECT_TRUE(a.physics.combustible);
  EXPECT_EQ(a.physics.material, "wood");
  EXPECT_EQ(t->targets[1].name, "crate");  // defaults to the model's stem
  EXPECT_EQ(t->find(2), &t->targets[0]);
  EXPECT_EQ(t->find(9), &t->targets[1]);
  EXPECT_EQ(t->find(3), nullptr);
}

TEST(Targets, ErrorsNameTheField) {
  const fs::path dir = test::scratchDir();
  writeBox(dir, "crate.glb", {0, 0, 0}, {1, 1, 1});
  struct Case {
    std::string json, expected;
  };
  const std::vector<Case> cases = {
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb","colour":"red"}]})", "targets[0].colour: unknown key"},
      {R"({"version":1,"targets":[{"marker":1,"markers":[2],"model":"crate.glb"}]})", "targets[0]: give exactly one"},
      {R"({"version":1,"targets":[{"marker":1,"model":"missing.glb"}]})", "targets[0].model: no such file"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb","units":"furlong"}]})", "targets[0].units"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb"},{"marker":1,"model":"crate.glb"}]})",
       "marker 1 is already placed by targets[0]"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb","mass_kg":-1}]})", "targets[0].mass_kg: must be > 0"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb","mass_kg":1,"density_kg_m3":3}]})", "not both"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb","restitution":1.5}]})", "targets[0].restitution"},
      {R"({"version":2,"targets":[]})", "version: expected 1"},
      {R"({"version":1,"targets":[{"marker":1,"model":"crate.glb"}]  )", "not valid JSON"},
  };
  for (const Case& c : cases) {
    auto t = parse(c.json, dir);
    ASSERT_FALSE(t.ok()) << c.json;
    EXPECT_NE(t.message().find(c.expected), std::string::npos) << t.message();
    EXPECT_NE(t.message().find("targets.json"), std::string::npos) << t.message();
  }
}

TEST(TargetModel, ClosedBoxVolumeIsExactAndAnOpenOneIsRejected) {
  core::Mesh box = test::boxMesh({-1, 0, 2}, {1, 3, 2.5f});
  auto v = scene::closedMeshVolume(box);
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR(*v, 2.0 * 3.0 * 0.5, 1e-6);
  box.indices.resize(box.indices.size() - 3);  // one triangle missing: a hole
  EXPECT_FALSE(scene::closedMeshVolume(box).has_value());
}

TEST(TargetModel, NormalisesUnitsAxesOriginAndYaw) {
  // A 40 x 60 x 100 cm box modelled y up in centimetres, its base centre at (10, 0, 20) cm... in the
  // file's y-up frame the base is the face y = lo.y.
  const fs::path dir = test::scratchDir();
  const fs::path file = writeBox(dir, "scan.glb", {-10, 5, 0}, {30, 105, 60});
  scene::TargetSpec spec;
  spec.model = file;
  spec.name = "scan";
  spec.units = "cm";
  spec.upAxis = 'y';
  spec.yawOffsetDeg = 90.0;
  spec.physics.densityKgM3 = 250.0;
  // glTF is read +Y up into bsvr's +Z up, so the box written from bsvr coordinates comes back as it
  // was; reading it "y up" then stands its y extent (100 cm) upright.
  auto p = scene::prepareTarget(spec);
  ASSERT_TRUE(p.ok()) << p.message();
  const core::Mesh flat = p->model.flatten();
  glm::vec3 lo, hi;
  ASSERT_TRUE(flat.bounds(lo, hi));
  // y up -> z up maps (x, y, z) to (x, -z, y): extents (40, 60, 100) cm; yaw 90 deg swaps x and y.
  EXPECT_NEAR(hi.x - lo.x, 0.60, 1e-5);
  EXPECT_NEAR(hi.y - lo.y, 0.40, 1e-5);
  EXPECT_NEAR(hi.z - lo.z, 1.00, 1e-5);
  EXPECT_NEAR(lo.z, 0.0, 1e-5);                 // standing on its base
  EXPECT_NEAR(0.5 * (lo.x + hi.x), 0.0, 1e-5);  // centred
  EXPECT_NEAR(0.5 * (lo.y + hi.y), 0.0, 1e-5);
  EXPECT_NEAR(p->size.z, 1.0, 1e-5);
  EXPECT_EQ(p->volumeMethod, "closed mesh");
  EXPECT_NEAR(p->volumeM3, 0.4 * 0.6 * 1.0, 1e-5);
  EXPECT_NEAR(p->massKg, 250.0 * 0.24, 1e-3);
  EXPECT_EQ(p->triangles, 12u);
}

TEST(TargetModel, OpenMeshFallsBackToTheBoundingBoxAndSaysSo) {
  core::Model m = test::boxModel({0, 0, 0}, {1, 2, 0.5f});
  m.meshes[0].indices.resize(m.meshes[0].indices.size() - 6);  // a missing face: an open box
  scene::TargetSpec spec;
  spec.model = "open.glb";
  auto p = scene::prepareTarget(spec, m);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->volumeMethod, "bounding box (mesh not closed)");
  EXPECT_NEAR(p->volumeM3, 1.0, 1e-6);
  EXPECT_NEAR(p->massKg, scene::PhysicalProperties::kDefaultDensity * 1.0, 1e-6);
}

TEST(TargetModel, RejectsFlatAndEmptyModelsAndNamesUnreadableFiles) {
  scene::TargetSpec spec;
  spec.model = "flat.glb";
  core::Model flat;
  core::Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  flat.addMeshNode(quad, "quad");
  auto a = scene::prepareTarget(spec, flat);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find("flat"), std::string::npos);
  auto b = scene::prepareTarget(spec, core::Model{});
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("no triangles"), std::string::npos);
  const fs::path dir = test::scratchDir();
  std::ofstream(dir / "broken.glb") << "glTF but not really";
  spec.model = dir / "broken.glb";
  auto c = scene::prepareTarget(spec);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.message().find("broken.glb"), std::string::npos) << c.message();
}

TEST(TargetModel, RealScannedModelKeepsItsTextureAndStandsOnItsBase) {
  BSVR_REQUIRE_EXTERNAL("models/Duck.glb");
  scene::TargetSpec spec;
  spec.model = test::externalDataDir() / "models/Duck.glb";
  spec.name = "duck";
  spec.scale = 0.25;
  auto p = scene::prepareTarget(spec);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_GE(p->textures, 1u);
  glm::vec3 lo, hi;
  ASSERT_TRUE(p->model.flatten().bounds(lo, hi));
  EXPECT_NEAR(lo.z, 0.0, 1e-5);
  EXPECT_NEAR(0.5 * (lo.x + hi.x), 0.0, 1e-4);
  EXPECT_NEAR(0.5 * (lo.y + hi.y), 0.0, 1e-4);
  // The duck is taller than it is flat and a few decimetres at this scale: upright, sane size.
  EXPECT_GT(p->size.z, 0.1);
  EXPECT_LT(p->size.z, 2.0);
  EXPECT_GT(p->massKg, 0.0);
}

}  // namespace
}  // namespace bsvr
