// The capture session end to end on a renderer-free platform (FakePlatform): exploration builds a
// map that matches the truth, the route is driven with its reverse pass, the recording reads back
// through engine/io's TUM reader, localisation stays within centimetres, and a cancelled run leaves
// a recording that is complete up to its last frame.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "FakePlatform.h"
#include "TestSupport.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/capture/CaptureSession.h"
#include "bsvr/mapping/route/RouteJson.h"

using namespace bsvr;
namespace fs = std::filesystem;

namespace {
mapping::CaptureOptions fastOptions() {
  mapping::CaptureOptions o;
  o.rgbdHz = 2.0;
  o.panoramaEveryMetres = 3.0;
  o.initialPose = core::Pose::fromXYYaw(1.0, 1.0, 0.3);
  return o;
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Cancels once the route following has reached `afterStops` stops.
class CancelDuringRoute final : public core::Progress {
 public:
  explicit CancelDuringRoute(std::size_t afterStops) : m_after(afterStops) {}

 protected:
  void onUpdate(bool) override {
    if (task() == "capture: following the route" && done() >= m_after) cancel();
  }

 private:
  std::size_t m_after;
};
}  // namespace

TEST(CaptureSession, ExploresMapsRoutesAndRecords) {
  const core::OccupancyGrid truth = test::twoRooms();
  test::FakePlatform robot(truth, core::Pose::fromXYYaw(1.0, 1.0, 0.3));
  const fs::path out = test::scratchDir() / "rec";
  core::SilentProgress progress;
  auto summary = mapping::runCapture(robot, fastOptions(), out, progress);
  ASSERT_TRUE(summary) << summary.message();
  EXPECT_TRUE(summary->completed);
  EXPECT_GE(summary->frontierGoals, 1u);

  // The map: every true wall cell inside the building is occupied in the map within one cell.
  auto map = io::readMapYaml(out / "grid.yaml");
  ASSERT_TRUE(map) << map.message();
  std::size_t walls = 0, found = 0;
  for (int y = 0; y < truth.height(); ++y)
    for (int x = 0; x < truth.width(); ++x) {
      if (truth.state(x, y) != core::CellState::Occupied) continue;
      ++walls;
      bool ok = false;
      for (int dy = -1; dy <= 1 && !ok; ++dy)
        for (int dx = -1; dx <= 1 && !ok; ++dx) {
          int mx, my;
          if (map->worldToCell(truth.cellCentre(x + dx, y + dy), mx, my) && map->state(mx, my) == core::CellState::Occupied)
            ok = true;
        }
      found += ok;
    }
  EXPECT_GT(static_cast<double>(found) / walls, 0.95) << found << " of " << walls;

  // The route: both rooms, with the reverse pass.
  auto route = mapping::readRouteJson(out / "route.json");
  ASSERT_TRUE(route) << route.message();
  const auto& r = route->route;
  ASSERT_GT(r.nodes.size(), 4u);
  for (std::size_t k = 0; k + r.reverseFrom < r.nodes.size() && k <= r.reverseFrom; ++k)
    EXPECT_EQ(r.nodes[r.reverseFrom + k], r.nodes[r.reverseFrom - k]);
  bool leftRoom = false, rightRoom = false;
  for (const auto& p : r.positions) (p.x < 6.0 ? leftRoom : rightRoom) = true;
  EXPECT_TRUE(leftRoom && rightRoom);
  EXPECT_GT(summary->coverage, 0.9);

  // The recording reads back through the TUM reader, with ground truth and odometry per frame.
  auto seq = io::readTumSequence(out);
  ASSERT_TRUE(seq) << seq.message();
  EXPECT_EQ(seq->frames.size(), summary->rgbdFrames);
  EXPECT_GT(summary->rgbdFrames, 10u);
  EXPECT_EQ(seq->groundTruth.size(), summary->rgbdFrames);
  auto odo = io::readTumTrajectory(out / "odometry.txt");
  ASSERT_TRUE(odo) << odo.message();
  EXPECT_EQ(odo->size(), summary->rgbdFrames);
  EXPECT_GT(summary->panoramas, 2u);
  for (const char* f : {"calibration.json", "recording.json", "route.png", "scans.txt", "panoramas.txt",
                        "robot_groundtruth.txt", "grid.pgm"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto manifest = readJson(out / "recording.json");
  EXPECT_TRUE(manifest.at("completed").get<bool>());

  // Localisation on the grid while following the route: centimetres, against the platform's truth.
  EXPECT_TRUE(summary->localization.haveTruth);
  EXPECT_LT(summary->localization.rmsPosition, 0.05);
  EXPECT_LT(summary->localization.rmsYawDeg, 1.5);
  std::printf("[ measured ] exploration %.0f s / %.1f m, SLAM RMS %.3f m %.2f deg; route %zu stops %.1f m, coverage "
              "%.1f %%; localisation RMS %.3f m %.2f deg (max %.3f m)\n",
              summary->explorationSeconds, summary->explorationDistance, summary->slam.rmsPosition,
              summary->slam.rmsYawDeg, summary->routeNodes, summary->routeLength, 100 * summary->coverage,
              summary->localization.rmsPosition, summary->localization.rmsYawDeg, summary->localization.maxPosition);
}

TEST(CaptureSession, CancelledRunLeavesACompleteRecordingUpToItsLastFrame) {
  test::FakePlatform robot(test::twoRooms(), core::Pose::fromXYYaw(1.0, 1.0, 0.3));
  const fs::path out = test::scratchDir() / "rec";
  CancelDuringRoute progress(3);
  auto summary = mapping::runCapture(robot, fastOptions(), out, progress);
  ASSERT_TRUE(summary) << summary.message();
  EXPECT_FALSE(summary->completed);
  EXPECT_FALSE(readJson(out / "recording.json").at("completed").get<bool>());
  auto seq = io::readTumSequence(out);
  ASSERT_TRUE(seq) << seq.message();  // every listed file exists and every line is whole
  EXPECT_EQ(seq->frames.size(), summary->rgbdFrames);
  EXPECT_EQ(readText(out / "rgb.txt").back(), '\n');
}

TEST(CaptureSession, SameSeedSameRecording) {
  const fs::path dir = test::scratchDir();
  for (const char* name : {"a", "b"}) {
    test::FakePlatform robot(test::twoRooms(), core::Pose::fromXYYaw(1.0, 1.0, 0.3), 7);
    mapping::CaptureOptions o = fastOptions();
    o.captureTimeLimit = 20.0;
    core::SilentProgress progress;
    ASSERT_TRUE(mapping::runCapture(robot, o, dir / name, progress));
  }
  EXPECT_EQ(readText(dir / "a/odometry.txt"), readText(dir / "b/odometry.txt"));
  EXPECT_EQ(readText(dir / "a/route.json"), readText(dir / "b/route.json"));
}

TEST(CaptureSession, RefusesANonEmptyOutputFolder) {
  test::FakePlatform robot(test::twoRooms(), core::Pose::fromXYYaw(1.0, 1.0, 0.3));
  const fs::path out = test::scratchDir();
  std::ofstream(out / "old.txt") << "x";
  core::SilentProgress progress;
  auto r = mapping::runCapture(robot, fastOptions(), out, progress);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("not empty"), std::string::npos) << r.message();
}

TEST(CaptureSession, OnAPriorMapSkipsExplorationAndLocalisesOnIt) {
  const core::OccupancyGrid truth = test::twoRooms();
  test::FakePlatform robot(truth, core::Pose::fromXYYaw(1.0, 1.0, 0.3), 5);
  mapping::CaptureOptions o = fastOptions();
  o.priorMap = truth;
  o.captureTimeLimit = 40.0;
  const fs::path out = test::scratchDir() / "rec";
  core::SilentProgress progress;
  auto summary = mapping::runCapture(robot, o, out, progress);
  ASSERT_TRUE(summary) << summary.message();
  EXPECT_FALSE(summary->explored);
  EXPECT_EQ(summary->frontierGoals, 0u);
  EXPECT_DOUBLE_EQ(summary->explorationDistance, 0.0);
  // The written grid is the prior map, cell for cell.
  auto map = io::readMapYaml(out / "grid.yaml");
  ASSERT_TRUE(map) << map.message();
  ASSERT_EQ(map->width(), truth.width());
  ASSERT_EQ(map->height(), truth.height());
  for (int y = 0; y < truth.height(); ++y)
    for (int x = 0; x < truth.width(); ++x) ASSERT_EQ(map->state(x, y), truth.state(x, y)) << x << "," << y;
  EXPECT_FALSE(readJson(out / "recording.json").at("exploration").at("explored").get<bool>());
  // Localisation on a map without drift: the matcher's own accuracy (walls at cell centres, 5 cm
  // cells, 1 cm + 0.5 % range noise) — well under the explored-map case's tolerance.
  EXPECT_GT(summary->localization.updates, 100u);
  EXPECT_LT(summary->localization.rmsPosition, 0.03);
  EXPECT_LT(summary->localization.rmsYawDeg, 1.0);
  EXPECT_GT(summary->rgbdFrames, 40u);
}

// A camera on a tilt unit nods while the route is followed: every RGB-D frame has its reading in
// camera_tilt.txt, the readings sweep the nod's range as a triangle wave (the unit is fast enough),
// and groundtruth.txt is the camera at its true tilt. A fixed camera writes no camera_tilt.txt.
TEST(CaptureSession, NodsTheCameraAndRecordsItsTilt) {
  const core::OccupancyGrid truth = test::twoRooms();
  test::FakePlatform robot(truth, core::Pose::fromXYYaw(1.0, 1.0, 0.3), 5);
  robot.addTiltUnit();
  mapping::CaptureOptions o = fastOptions();
  o.priorMap = truth;
  o.captureTimeLimit = 30.0;
  o.rgbdHz = 10.0;
  o.nod = {true, glm::radians(0.0), glm::radians(30.0), 4.0};
  const fs::path out = test::scratchDir() / "rec";
  core::SilentProgress progress;
  auto summary = mapping::runCapture(robot, o, out, progress);
  ASSERT_TRUE(summary) << summary.message();
  auto tilts = io::readTumList(out / "camera_tilt.txt");
  ASSERT_TRUE(tilts) << tilts.message();
  auto rgb = io::readTumList(out / "rgb.txt");
  ASSERT_TRUE(rgb) << rgb.message();
  ASSERT_EQ(tilts->size(), rgb->size());
  double lo = 1e9, hi = -1e9, maxStep = 0.0;
  for (std::size_t i = 0; i < tilts->size(); ++i) {
    EXPECT_EQ((*tilts)[i].timestamp, (*rgb)[i].timestamp);
    const double t = glm::degrees(std::stod((*tilts)[i].value)) - 0.01;  // the fake's reading offset
    lo = std::min(lo, t);
    hi = std::max(hi, t);
    if (i > 0) maxStep = std::max(maxStep, std::abs(t - (glm::degrees(std::stod((*tilts)[i - 1].value)) - 0.01)));
  }
  // 30 degrees up and back every 4 s is 15 degrees/s, under the unit's 20: the full sweep is reached.
  EXPECT_NEAR(lo, 0.0, 0.5);
  EXPECT_NEAR(hi, 30.0, 2.0);
  EXPECT_LT(maxStep, 15.0 / 10.0 + 0.6);  // 10 frames/s
  // The ground truth is at the true tilt, 0.01 degree under the reading.
  auto gt = io::readTumTrajectory(out / "groundtruth.txt");
  auto base = io::readTumTrajectory(out / "robot_groundtruth.txt");
  ASSERT_TRUE(gt && base);
  ASSERT_EQ(gt->size(), tilts->size());
  const core::Pose mount = robot.calibration().rgbdMount;
  for (std::size_t i = 0; i < gt->size(); i += 7) {
    const double trueTilt = std::stod((*tilts)[i].value) - glm::radians(0.01);
    const core::Pose expected = (*base)[i].pose * core::tiltedMount(mount, trueTilt);
    EXPECT_LT(glm::degrees(core::Pose::rotationAngle((*gt)[i].pose, expected)), 1e-4) << i;
  }
  const nlohmann::json nod = readJson(out / "recording.json").at("camera_nod");
  EXPECT_TRUE(nod.at("enabled").get<bool>());
  EXPECT_DOUBLE_EQ(nod.at("high_deg").get<double>(), 30.0);

  // Without a tilt unit (or with the nod off) there is no camera_tilt.txt.
  test::FakePlatform fixed(truth, core::Pose::fromXYYaw(1.0, 1.0, 0.3), 5);
  o.captureTimeLimit = 5.0;
  const fs::path out2 = test::scratchDir() / "rec-fixed";
  ASSERT_TRUE(mapping::runCapture(fixed, o, out2, progress));
  EXPECT_FALSE(fs::exists(out2 / "camera_tilt.txt"));
}

TEST(CaptureSession, PriorMapWithoutWallsIsRefused) {
  core::OccupancyGrid empty(40, 40, 0.05, core::Pose::fromXYYaw(0, 0, 0));
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x) empty.setProbability(x, y, 0.05);
  test::FakePlatform robot(test::twoRooms(), core::Pose::fromXYYaw(1.0, 1.0, 0.3));
  mapping::CaptureOptions o = fastOptions();
  o.priorMap = empty;
  core::SilentProgress progress;
  auto r = mapping::runCapture(robot, o, test::scratchDir() / "rec", progress);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("no occupied cell"), std::string::npos) << r.message();
}
