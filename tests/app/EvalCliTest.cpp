// `bsvr eval traj` and `bsvr eval map` as a user meets them: JSON on stdout for good input, one
// message naming the file (and line) for a malformed or missing one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "TestSupport.h"
#include "bsvr/core/Mesh.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Ply.h"
#include "bsvr/io/Tum.h"

namespace fs = std::filesystem;

namespace {
struct EvalCmd {
  int code = -1;
  std::string out, err;
};

EvalCmd runEval(const std::string& args, const fs::path& dir) {
  const fs::path errFile = dir / "stderr.txt";
  const std::string cmd = "\"" BSVR_EXE "\" eval traj " + args + " 2>\"" + errFile.string() + "\"";
  EvalCmd r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errFile);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }

// 6 s at 30 Hz on a curve; the estimate is the truth shifted by `offset` in the world.
void writePair(const fs::path& dir, const glm::dvec3& offset) {
  std::vector<bsvr::io::TumPose> gt, est;
  for (int k = 0; k < 180; ++k) {
    const double t = 100.0 + k / 30.0;
    const glm::dvec3 p(std::cos(0.4 * t), std::sin(0.6 * t), 0.2 * std::sin(t));
    const bsvr::core::Pose pose = bsvr::core::Pose::fromEulerZYX(0.2 * t, 0.0, 0.1, p);
    gt.push_back({t, pose});
    est.push_back({t, bsvr::core::Pose(pose.rotation(), p + offset)});
  }
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "gt.txt", gt));
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "est.txt", est));
}
}  // namespace

TEST(EvalCli, TrajPrintsJsonWithAlignedAndUnalignedError) {
  const fs::path dir = bsvr::test::scratchDir();
  const glm::dvec3 off(0.1, 0.2, -0.2);  // |off| = 0.3
  writePair(dir, off);
  const EvalCmd r = runEval(q(dir / "est.txt") + " " + q(dir / "gt.txt"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_EQ(j["ate"]["pairs"].get<int>(), 180);
  // The file holds 6 decimals of position: the aligned error is that rounding, not the offset.
  EXPECT_LT(j["ate"]["translational_error"]["rmse"].get<double>(), 2e-6);
  EXPECT_NEAR(j["ate"]["unaligned_translational_error"]["rmse"].get<double>(), 0.3, 2e-6);
  EXPECT_EQ(j["rpe"]["delta_unit"].get<std::string>(), "s");
  EXPECT_LT(j["rpe"]["translational_error"]["max"].get<double>(), 1e-5);

  const EvalCmd na = runEval(q(dir / "est.txt") + " " + q(dir / "gt.txt") + " --no-align --delta 2 --delta-unit f", dir);
  ASSERT_EQ(na.code, 0) << na.err;
  const auto k = nlohmann::json::parse(na.out, nullptr, false);
  ASSERT_FALSE(k.is_discarded()) << na.out;
  EXPECT_FALSE(k["ate"]["aligned"].get<bool>());
  EXPECT_NEAR(k["ate"]["translational_error"]["rmse"].get<double>(), 0.3, 2e-6);
  EXPECT_EQ(k["rpe"]["delta_unit"].get<std::string>(), "f");
  EXPECT_EQ(k["rpe"]["pairs"].get<int>(), 177);  // j = i + 2 < 179

  // A clock offset: shifted estimate timestamps associate only with --offset.
  std::vector<bsvr::io::TumPose> shifted;
  auto est = bsvr::io::readTumTrajectory(dir / "est.txt");
  ASSERT_TRUE(est) << est.message();
  for (auto p : *est) shifted.push_back({p.timestamp - 10.0, p.pose});
  ASSERT_TRUE(bsvr::io::writeTumTrajectory(dir / "shifted.txt", shifted));
  const EvalCmd noOff = runEval(q(dir / "shifted.txt") + " " + q(dir / "gt.txt"), dir);
  EXPECT_EQ(noOff.code, 1);
  EXPECT_NE(noOff.err.find("0 pose pair(s)"), std::string::npos) << noOff.err;
  EXPECT_TRUE(noOff.out.empty()) << noOff.out;
  const EvalCmd withOff = runEval(q(dir / "shifted.txt") + " " + q(dir / "gt.txt") + " --offset 10", dir);
  ASSERT_EQ(withOff.code, 0) << withOff.err;
  EXPECT_NE(withOff.out.find("\"pairs\": 180"), std::string::npos) << withOff.out;
}

TEST(EvalCli, MalformedFileGivesOneMessageWithFileAndLine) {
  const fs::path dir = bsvr::test::scratchDir();
  writePair(dir, glm::dvec3(0.0));
  {
    std::ofstream f(dir / "broken.txt");
    f << "# timestamp tx ty tz qx qy qz qw\n100.0 0 0 0 0 0 0 1\n100.1 0 0 0 0 0 1\n";
  }
  const EvalCmd r = runEval(q(dir / "broken.txt") + " " + q(dir / "gt.txt"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("broken.txt"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 3"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;

  const EvalCmd missing = runEval(q(dir / "est.txt") + " " + q(dir / "absent.txt"), dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("absent.txt"), std::string::npos) << missing.err;
}

namespace {
EvalCmd runEvalMapCmd(const std::string& args, const fs::path& dir) {
  const fs::path errFile = dir / "stderr.txt";
  const std::string cmd = "\"" BSVR_EXE "\" eval map " + args + " 2>\"" + errFile.string() + "\"";
  EvalCmd r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errFile);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

// A 2 m x 2 m x 2.5 m room (floor and four walls) as truth.glb, and a cloud on a 5 cm lattice on
// the walls and floor, 1 cm inside the room and at least 0.1 m from the edges: every point is
// exactly 1 cm from the truth.
void writeRoomBundle(const fs::path& mapDir, const fs::path& truthDir) {
  fs::create_directories(mapDir);
  fs::create_directories(truthDir);
  struct Face {
    glm::vec3 o, u, v, inward;
  };
  const std::vector<Face> faces = {{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}},
                                   {{0, 0, 0}, {0, 2, 0}, {0, 0, 2.5f}, {1, 0, 0}},
                                   {{2, 0, 0}, {0, 0, 2.5f}, {0, 2, 0}, {-1, 0, 0}},
                                   {{0, 0, 0}, {0, 0, 2.5f}, {2, 0, 0}, {0, 1, 0}},
                                   {{0, 2, 0}, {2, 0, 0}, {0, 0, 2.5f}, {0, -1, 0}}};
  bsvr::core::Mesh mesh;
  bsvr::core::PointCloud cloud;
  for (const Face& f : faces) {
    const auto b = static_cast<std::uint32_t>(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), {f.o, f.o + f.u, f.o + f.u + f.v, f.o + f.v});
    mesh.indices.insert(mesh.indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    const float lu = glm::length(f.u), lv = glm::length(f.v);
    for (float a = 0.1f; a <= lu - 0.1f; a += 0.05f)
      for (float c = 0.1f; c <= lv - 0.1f; c += 0.05f)
        cloud.positions.push_back(f.o + (a / lu) * f.u + (c / lv) * f.v + 0.01f * f.inward);
  }
  mesh.computeNormals();
  bsvr::core::Model model;
  model.addMeshNode(mesh, "room");
  ASSERT_TRUE(bsvr::io::writeGltf(model, truthDir / "truth.glb"));
  ASSERT_TRUE(bsvr::io::writePly(cloud, mapDir / "cloud.ply"));
}
}  // namespace

TEST(EvalCli, MapPrintsDistanceAndCoverageJson) {
  const fs::path dir = bsvr::test::scratchDir();
  writeRoomBundle(dir / "map", dir / "truth");
  const EvalCmd r = runEvalMapCmd(q(dir / "map") + " --truth " + q(dir / "truth"), dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  const int n = j["cloud_points"].get<int>();
  EXPECT_GT(n, 5000);
  EXPECT_EQ(j["truth_triangles"].get<int>(), 10);
  EXPECT_NEAR(j["distance"]["rms"].get<double>(), 0.01, 1e-6);
  EXPECT_NEAR(j["distance"]["max"].get<double>(), 0.01, 1e-6);
  EXPECT_EQ(j["distance"]["outliers"].get<int>(), 0);
  EXPECT_DOUBLE_EQ(j["distance"]["within_2cm"].get<double>(), 1.0);
  EXPECT_GT(j["coverage"]["walls"]["samples"].get<int>(), 0);
  EXPECT_TRUE(j["laser_height"]["map_grid"].is_null());  // the bundle has no grid

  // An outlier cut below 1 cm makes every point an outlier.
  const EvalCmd cut = runEvalMapCmd(q(dir / "map") + " --truth " + q(dir / "truth") + " --max-distance 0.005", dir);
  ASSERT_EQ(cut.code, 0) << cut.err;
  const auto k = nlohmann::json::parse(cut.out, nullptr, false);
  ASSERT_FALSE(k.is_discarded()) << cut.out;
  EXPECT_EQ(k["distance"]["outliers"].get<int>(), n);
  EXPECT_DOUBLE_EQ(k["options"]["max_distance"].get<double>(), 0.005);

  // --uncovered writes the samples no point covers, as many as the JSON's counts say (the bundle's
  // points stop short of the room's edges); a folder that does not exist is one clear error, no JSON.
  const EvalCmd unc = runEvalMapCmd(q(dir / "map") + " --truth " + q(dir / "truth") + " --uncovered " +
                                        q(dir / "missing.ply"), dir);
  ASSERT_EQ(unc.code, 0) << unc.err;
  const auto u = nlohmann::json::parse(unc.out, nullptr, false);
  ASSERT_FALSE(u.is_discarded()) << unc.out;
  const auto missingCount = [](const nlohmann::json& c) { return c["samples"].get<long>() - c["covered"].get<long>(); };
  const long expected = missingCount(u["coverage"]["walls"]) + missingCount(u["coverage"]["floor"]);
  std::printf("[ measured ] %ld uncovered samples\n", expected);
  ASSERT_GT(expected, 0);
  auto ply = bsvr::io::readPly(dir / "missing.ply");
  ASSERT_TRUE(ply) << ply.message();
  EXPECT_EQ(static_cast<long>(ply->size()), expected);
  const EvalCmd bad = runEvalMapCmd(q(dir / "map") + " --truth " + q(dir / "truth") + " --uncovered " +
                                        q(dir / "no-such-folder" / "missing.ply"), dir);
  EXPECT_EQ(bad.code, 1);
  EXPECT_TRUE(bad.out.empty()) << bad.out;
  EXPECT_NE(bad.err.find("no-such-folder"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}

TEST(EvalCli, MapWithoutCloudGivesOneMessage) {
  const fs::path dir = bsvr::test::scratchDir();
  writeRoomBundle(dir / "map", dir / "truth");
  fs::remove(dir / "map" / "cloud.ply");
  const EvalCmd r = runEvalMapCmd(q(dir / "map") + " --truth " + q(dir / "truth"), dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("cloud.ply"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}
