// `bsvr simulate` and `bsvr render RUNDIR --time T` as a user runs them, on the shipped study.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>

#include "CliRun.h"
#include "TestSupport.h"
#include "bsvr/io/Image.h"

namespace fs = std::filesystem;
using bsvr::test::CmdResult;

namespace {
CmdResult run(const std::string& args, const std::string& env = "") { return bsvr::test::runBsvr(args, env); }
std::string q(const fs::path& p) { return bsvr::test::quoted(p); }

}  // namespace

TEST(SimulateCli, ShippedStudyGivesTheMechanicsAndFireScienceAnswers) {
  const fs::path dir = bsvr::test::scratchDir();
  const fs::path scenario = bsvr::test::sourceDir() / "assets/scenarios/shake-and-burn.json";
  const CmdResult s = run("simulate " + q(scenario) + " --out " + q(dir / "run"));
  ASSERT_EQ(s.code, 0) << s.output;
  EXPECT_NE(s.output.find("real-time factor"), std::string::npos) << s.output;
  std::ifstream in(dir / "run/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  std::map<std::string, nlohmann::json> t;
  for (const auto& x : j["targets"]) t[x["id"].get<std::string>()] = x;
  EXPECT_TRUE(t["low_mu"]["slid"].get<bool>());
  EXPECT_FALSE(t["high_mu"]["slid"].get<bool>());
  EXPECT_TRUE(t["slender"]["toppled"].get<bool>());
  EXPECT_FALSE(t["drum"]["toppled"].get<bool>());  // b/h = 0.25/0.45 = 0.56 > 0.35
  EXPECT_TRUE(t["crate"]["burnt"].get<bool>());
  EXPECT_NEAR(t["crate"]["ignition_s"].get<double>(), 89.5, 0.2);
  EXPECT_NEAR(j["ground"]["pga_g"].get<double>(), 0.35, 1e-3);
  ASSERT_EQ(j["rooms"].size(), 1u);
  EXPECT_LT(j["rooms"][0]["min_layer_height_m"].get<double>(), 2.0);

  // The run at 100 s: the fire is drawn (warm bright pixels where it stands).
  const fs::path png = dir / "t100.png";
  const CmdResult r = run("render " + q(dir / "run") + " --time 100 --eye 6,-5,1.2 --target 1.5,0.5,0.6 --size 320x210 --out " +
                          q(png));
  ASSERT_EQ(r.code, 0) << r.output;
  auto img = bsvr::io::readImage(png);
  ASSERT_TRUE(img) << img.message();
  int warm = 0;
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      const std::uint8_t* p = img->data.data() + (static_cast<std::size_t>(y) * img->width + x) * img->channels;
      if (p[0] > 180 && p[0] > p[1] + 40 && p[1] > p[2]) ++warm;
    }
  EXPECT_GT(warm, 20) << "no flame in the picture";

  // --time on something that is not a run, and a broken scenario: one clear error each.
  const CmdResult notRun = run("render " + q(scenario) + " --time 3 --out " + q(dir / "x.png"));
  EXPECT_EQ(notRun.code, 1);
  EXPECT_NE(notRun.output.find("--time"), std::string::npos) << notRun.output;
  std::ofstream(dir / "bad.json") << R"({"version":1,"ground":"plane","targets":[{"id":"b","shape":"box","size":[1,1,1],)"
                                  << R"("mass_kg":0,"position":[0,0,0]}]})";
  const CmdResult bad = run("simulate " + q(dir / "bad.json") + " --out " + q(dir / "badrun"));
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.output.find("targets[0].mass_kg"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "badrun"));
}

TEST(SimulateCli, PeopleOnAFloorPlanAreRenderedByState) {
  const fs::path dir = bsvr::test::scratchDir();
  std::ofstream(dir / "hall.json") << R"({"version":1,"units":"m","levels":[{"id":0,
      "walkable":[{"outer":[[0,0],[12,0],[12,8],[0,8]]}],
      "exits":[{"id":"east","polygon":[[12,3.5],[12.5,3.5],[12.5,4.5],[12,4.5]]}]}]})";
  std::ofstream(dir / "scenario.json") << R"({"version":1,"floorplan":"hall.json","duration_s":20,"seed":2,
      "agents":[{"count":25,"area":[[1,1],[5,1],[5,7],[1,7]],"premovement":{"dist":"uniform","min":0,"max":3}}]})";
  const CmdResult s = run("simulate " + q(dir / "scenario.json") + " --out " + q(dir / "run"));
  ASSERT_EQ(s.code, 0) << s.output;
  std::ifstream in(dir / "run/summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["evacuation"]["people"].get<int>(), 25);
  EXPECT_TRUE(fs::exists(dir / "run/trajectories.csv"));
  const fs::path png = dir / "people.png";
  const CmdResult r = run("render " + q(dir / "run") + " --time 4 --eye 6,-5,8 --target 6,4,0 --size 240x160 --out " + q(png));
  ASSERT_EQ(r.code, 0) << r.output;
  auto img = bsvr::io::readImage(png);
  ASSERT_TRUE(img) << img.message();
  int green = 0;
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x) {
      const std::uint8_t* p = img->data.data() + (static_cast<std::size_t>(y) * img->width + x) * img->channels;
      if (p[1] > 120 && p[1] > p[0] + 40 && p[1] > p[2] + 20) ++green;
    }
  EXPECT_GT(green, 50) << "moving people are drawn green";
}
