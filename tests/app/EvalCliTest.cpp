// `bsvr eval traj` as a user meets it: JSON on stdout for good files, one message naming the file and
// line for a malformed one.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "TestSupport.h"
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
