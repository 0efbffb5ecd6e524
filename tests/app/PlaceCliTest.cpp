// The operation-target pipeline as a user runs it on the sample office: capture a few seconds in the
// meeting room (six markers on its floor), map, polygonize, find the markers and place the models,
// then render the scene. Positions are checked against the building's markers.json.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "CliRun.h"
#include "TestSupport.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"

namespace fs = std::filesystem;
using bsvr::test::CmdResult;

namespace {
CmdResult run(const std::string& args, const std::string& env = "") { return bsvr::test::runBsvr(args, env); }
std::string q(const fs::path& p) { return bsvr::test::quoted(p); }


nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(PlaceCli, CaptureMapPolygonizePlaceAndRender) {
  const fs::path dir = bsvr::test::scratchDir();
  const fs::path office = bsvr::test::sourceDir() / "assets/buildings/office";
  ASSERT_EQ(run("building generate " + q(office) + " --out " + q(dir / "truth")).code, 0);
  // The meeting room, facing its table: localising on the building's own grid (1-2 cm), 2048 panoramas.
  const CmdResult c = run("capture --building " + q(dir / "truth") + " --grid " + q(dir / "truth/grid.yaml") + " --out " +
                          q(dir / "rec") + " --seed 2 --start 4,4.3,-90 --rgbd-hz 3 --panorama-width 2048 " +
                          "--panorama-every 3 --capture-seconds 8");
  ASSERT_EQ(c.code, 0) << c.output;
  const CmdResult m = run("map " + q(dir / "rec") + " --out " + q(dir / "map"));
  ASSERT_EQ(m.code, 0) << m.output;

  const CmdResult p = run("polygonize " + q(dir / "map"));
  ASSERT_EQ(p.code, 0) << p.output;
  auto polygons = bsvr::io::readGltf(dir / "map/polygons.glb");
  ASSERT_TRUE(polygons) << polygons.message();
  bool floor = false;
  for (const auto& n : polygons->nodes) floor |= n.extrasJson.find("\"floor\"") != std::string::npos;
  EXPECT_TRUE(floor) << "the meeting room's floor is a polygon";

  const CmdResult place = run("place " + q(dir / "map") + " --recording " + q(dir / "rec") + " --targets " +
                              q(office / "targets.json") + " --out " + q(dir / "scene/scene.json"));
  ASSERT_EQ(place.code, 0) << place.output;
  // Markers elsewhere in the office were never in view: reported, not an error.
  EXPECT_NE(place.output.find("never detected"), std::string::npos) << place.output;

  const nlohmann::json scene = readJson(dir / "scene/scene.json");
  const nlohmann::json truth = readJson(dir / "truth/markers.json");
  std::map<int, nlohmann::json> truthById;
  for (const auto& t : truth["markers"]) truthById[t["id"].get<int>()] = t;
  ASSERT_GE(scene["targets"].size(), 3u) << place.output;
  for (const auto& t : scene["targets"]) {
    const int id = t["marker"].get<int>();
    ASSERT_TRUE(truthById.count(id)) << "false id " << id;
    const auto& tp = truthById[id]["position"];
    const double dx = t["position"][0].get<double>() - tp[0].get<double>();
    const double dy = t["position"][1].get<double>() - tp[1].get<double>();
    // Localisation on the building grid is good to about 2 cm, marker detection to about 1 cm: 4 cm.
    EXPECT_LT(std::hypot(dx, dy), 0.04) << "marker " << id;
    double dyaw = t["yaw_deg"].get<double>() - truthById[id]["yaw_deg"].get<double>();
    dyaw = std::remainder(dyaw, 360.0);
    EXPECT_LT(std::abs(dyaw), 2.0) << "marker " << id;
    const std::string expectedKind = truthById[id]["kind"].get<std::string>();
    EXPECT_EQ(t["name"].get<std::string>(), expectedKind) << "marker " << id;
    EXPECT_GT(t["mass_kg"].get<double>(), 0.0);
  }

  const fs::path png = dir / "scene.png";
  const CmdResult r = run("render " + q(dir / "scene/scene.json") + " --eye 4,5.2,2.2 --target 4,2.5,0.3 --size 320x240 --out " +
                          q(png));
  ASSERT_EQ(r.code, 0) << r.output;
  auto img = bsvr::io::readImage(png);
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(img->width, 320);

  // Bad input: a targets.json naming a missing model fails before any detection, naming the file.
  std::ofstream(dir / "bad.json") << R"({"version":1,"targets":[{"marker":6,"model":"nowhere.glb"}]})";
  const CmdResult bad = run("place " + q(dir / "map") + " --recording " + q(dir / "rec") + " --targets " + q(dir / "bad.json") +
                            " --out " + q(dir / "scene2.json"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("nowhere.glb"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "scene2.json"));
}

TEST(PlaceCli, RealScannedModelIsPlacedUprightAndRendered) {
  BSVR_REQUIRE_EXTERNAL("models/Duck.glb");
  const fs::path dir = bsvr::test::scratchDir();
  // A map bundle with nothing but a small grey floor cloud, and a scene placing the Khronos duck
  // (about 1.6 m across as authored) by hand at (1, 1), scaled to about 0.5 m.
  fs::create_directories(dir / "map");
  {
    std::ofstream ply(dir / "map/cloud.ply");
    ply << "ply\nformat ascii 1.0\nelement vertex 441\nproperty float x\nproperty float y\nproperty float z\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
    for (int i = 0; i <= 20; ++i)
      for (int j = 0; j <= 20; ++j) ply << 0.1 * i << " " << 0.1 * j << " 0 120 120 120\n";
  }
  const fs::path duck = bsvr::test::externalDataDir() / "models/Duck.glb";
  std::ofstream(dir / "scene.json") << R"({"version":1,"units":"m","map":"map","targets":[{"id":"duck_1","marker":1,)"
                                    << R"("name":"duck","model":")" << duck.string()
                                    << R"(","units":"m","scale":0.33,"position":[1,1,0],"yaw_deg":0,"mass_kg":1}]})";
  const fs::path png = dir / "duck.png";
  const CmdResult r = run("render " + q(dir / "scene.json") + " --eye 1,-0.5,0.6 --target 1,1,0.2 --size 160x120 --out " + q(png));
  ASSERT_EQ(r.code, 0) << r.output;
  auto img = bsvr::io::readImage(png);
  ASSERT_TRUE(img) << img.message();
  // The duck's texture is yellow: strong red and green, little blue, around the image centre.
  int yellow = 0;
  const int c = img->channels;
  for (int y = 30; y < 90; ++y)
    for (int x = 40; x < 120; ++x) {
      const std::uint8_t* p = img->data.data() + (static_cast<std::size_t>(y) * img->width + x) * c;
      if (p[0] > 150 && p[1] > 120 && p[2] < 90) ++yellow;
    }
  EXPECT_GT(yellow, 300) << "the duck is not in view";
  // Missing model: one error naming the file.
  std::ofstream(dir / "bad.json") << R"({"version":1,"map":"map","targets":[{"id":"x","model":"gone.glb","position":[0,0,0],"yaw_deg":0}]})";
  const CmdResult bad = run("render " + q(dir / "bad.json") + " --out " + q(dir / "bad.png"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("gone.glb"), std::string::npos) << bad.output;
}
