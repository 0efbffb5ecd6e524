// The marker map: robust merging (outliers, yaw wrap-around, preferring panoramas), markers.json and
// the evaluation, and mapMarkers end to end on a small recording captured by the simulated robot
// (panoramas placed by a trajectory.txt, unknown ids reported, errors within the issue's goals).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <fstream>
#include <numbers>

#include "MarkerTestSupport.h"
#include "TestSupport.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/capture/RecordingWriter.h"
#include "bsvr/mapping/markers/MarkerMap.h"

namespace bsvr::mapping {
namespace {
using namespace testing;
namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

PlacedMarkerObservation placed(int id, double x, double y, double yawDeg, double distance,
                               MarkerSource source = MarkerSource::Panorama) {
  PlacedMarkerObservation p;
  p.id = id;
  p.source = source;
  p.worldFromMarker = core::Pose::fromXYYaw(x, y, yawDeg * kDeg, 0.0);
  p.floorSnapped = true;
  p.distance = distance;
  return p;
}

TEST(MarkerMerge, RejectsOutliersWrapsYawAndPrefersPanoramas) {
  std::vector<PlacedMarkerObservation> obs = {
      placed(3, 1.000, 2.000, 179.0, 1.0), placed(3, 1.004, 2.002, -179.0, 1.0), placed(3, 0.998, 1.996, 180.0, 2.0),
      placed(3, 1.300, 2.000, 0.0, 0.8),  // 30 cm off (a misplaced panorama): rejected
      placed(3, 5.0, 5.0, 0.0, 0.6, MarkerSource::Rgbd),  // RGB-D ignored while panoramas exist
      placed(8, 4.0, 4.0, 90.0, 1.5, MarkerSource::Rgbd), placed(8, 4.01, 4.0, 92.0, 3.0, MarkerSource::Rgbd),
  };
  MarkerMapOptions o;
  const auto est = mergeMarkerObservations(obs, o);
  ASSERT_EQ(est.size(), 2u);
  const MarkerEstimate& a = est[0];
  EXPECT_EQ(a.id, 3);
  EXPECT_EQ(a.source, "panorama");
  EXPECT_EQ(a.observations, 3u);
  EXPECT_EQ(a.rejected, 1u);
  EXPECT_NEAR(a.position.x, 1.0, 0.004);
  EXPECT_NEAR(a.position.y, 2.0, 0.004);
  EXPECT_NEAR(std::abs(a.yawDeg), 180.0, 1.0);  // the circular mean of 179, -179 and 180, not 60
  EXPECT_TRUE(a.floorSnapped);
  EXPECT_NEAR(a.worldFromMarker.rotate({0, 0, 1}).z, 1.0, 1e-12);
  EXPECT_LT(a.spread, 0.005);
  const MarkerEstimate& b = est[1];
  EXPECT_EQ(b.id, 8);
  EXPECT_EQ(b.source, "rgbd");
  // Weighted towards the closer camera (weight 1 / d^2: 4x the far one).
  EXPECT_NEAR(b.position.x, 4.0 + 0.01 * 0.2, 1e-9);
  EXPECT_NEAR(b.yawDeg, 90.4, 0.01);
  EXPECT_DOUBLE_EQ(b.nearestDistance, 1.5);
}

TEST(MarkerEval, MarkersJsonAndErrors) {
  const fs::path dir = test::scratchDir();
  std::ofstream(dir / "markers.json") << R"({"markers":[
    {"id":1,"dictionary":"DICT_4X4_50","size_m":0.2,"position":[1,2,0.001],"yaw_deg":90},
    {"id":2,"dictionary":"DICT_4X4_50","size_m":0.2,"position":[5,2,0.001],"yaw_deg":-170},
    {"id":4,"dictionary":"DICT_4X4_50","size_m":0.2,"position":[9,9,0.001],"yaw_deg":0}]})";
  auto truth = readMarkersJson(dir / "markers.json");
  ASSERT_TRUE(truth) << truth.message();
  ASSERT_EQ(truth->size(), 3u);
  std::vector<MarkerEstimate> est(3);
  est[0].id = 1, est[0].position = {1.01, 2.0, 0.0}, est[0].yawDeg = 91.0;
  est[1].id = 2, est[1].position = {5.0, 2.0, 0.001}, est[1].yawDeg = 175.0;  // 15 deg across the wrap
  est[2].id = 7;                                                                // not in the truth
  const MarkerEvaluation ev = evaluateMarkers(est, *truth, std::vector<int>{1, 2});
  EXPECT_EQ(ev.total, 3u);
  EXPECT_EQ(ev.found, 2u);
  EXPECT_EQ(ev.visible, 2u);
  EXPECT_EQ(ev.foundVisible, 2u);
  ASSERT_EQ(ev.falseIds, std::vector<int>{7});
  EXPECT_NEAR(ev.entries[0].positionError, std::hypot(0.01, 0.001), 1e-12);
  EXPECT_NEAR(ev.entries[0].horizontalError, 0.01, 1e-12);
  EXPECT_NEAR(ev.entries[1].yawErrorDeg, 15.0, 1e-9);
  EXPECT_FALSE(ev.entries[2].found);
  EXPECT_FALSE(ev.entries[2].visible);
  EXPECT_NEAR(ev.maxYawDeg, 15.0, 1e-9);

  std::ofstream(dir / "bad.json") << R"({"markers":[{"id":1,"position":[1,2],"yaw_deg":0}]})";
  auto bad = readMarkersJson(dir / "bad.json");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("markers[0].position"), std::string::npos) << bad.message();
  auto missing = readMarkersJson(dir / "nope.json");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.message().find("nope.json"), std::string::npos) << missing.message();
}

TEST(MarkerEval, VisibilityFollowsRangeAndWalls) {
  // The office's meeting room (walls at x = 7.95 and y = 4.95) seen from (2, 2.5, 1.2): markers 11 and
  // 6 inside; markers 0 and 1 (y > 9) are behind the wall; marker 2 is out of range.
  const glm::dvec3 cam(2.0, 2.5, 1.2);
  const auto ids = visibleMarkerIds(officeMarkers(), {cam}, 4.0, officeDir() / "grid.yaml");
  auto has = [&](int id) { return std::find(ids.begin(), ids.end(), id) != ids.end(); };
  EXPECT_TRUE(has(11));
  EXPECT_TRUE(has(6));
  EXPECT_FALSE(has(2));
  // Without the grid, range alone: marker 1 at (3.5, 9.3), 4.9 m from (2.0, 4.6) behind the room's
  // y = 4.95 wall (the line crosses it at x = 2.1, west of the door at x = 3.3 .. 4.7), counts.
  const glm::dvec3 nearWall(2.0, 4.6, 1.2);
  const auto idsGrid = visibleMarkerIds(officeMarkers(), {nearWall}, 6.0, officeDir() / "grid.yaml");
  const auto idsRange = visibleMarkerIds(officeMarkers(), {nearWall}, 6.0, std::nullopt);
  auto in = [](const std::vector<int>& v, int id) { return std::find(v.begin(), v.end(), id) != v.end(); };
  EXPECT_TRUE(in(idsRange, 1));
  EXPECT_FALSE(in(idsGrid, 1));
}

// A three-stop recording of the meeting room: RGB-D frame + panorama at each stop, the trajectory
// of the true camera poses as the map bundle's trajectory.txt.
struct SmallRecording {
  fs::path rec, map;
};
SmallRecording captureSmallRecording() {
  const fs::path dir = test::scratchDir();
  SmallRecording s{dir / "rec", dir / "map"};
  auto robot = makeRobot(1.8, 2.5, 0.0);
  auto writer = RecordingWriter::create(s.rec);
  BSVR_ASSERT(writer.ok(), writer.message());
  BSVR_ASSERT((*writer)->writeCalibration(robot->calibration()).ok(), "calibration");
  std::vector<io::TumPose> traj;
  const glm::dvec3 stops[] = {{1.8, 2.5, 0.0}, {3.2, 2.5, 0.0}, {4.5, 2.0, 1.2}};
  for (const glm::dvec3& p : stops) {
    BSVR_ASSERT(robot->setTruePose(p.x, p.y, p.z).ok(), "pose");
    robot->drive(0.0, 0.0, 2.0);  // time passes, the robot stands
    auto frame = robot->captureRgbd();
    BSVR_ASSERT(frame.ok(), frame.message());
    const core::Pose base = *robot->truePose();
    BSVR_ASSERT((*writer)->addRgbd(*frame, base, base, robot->calibration().rgbdMount, 5000.0).ok(), "rgbd");
    auto pano = robot->capturePanorama();
    BSVR_ASSERT(pano.ok(), pano.message());
    BSVR_ASSERT((*writer)->addPanorama(*pano, base).ok(), "panorama");
    // The robot stands: the trajectory holds its pose a little before and after as well (as a
    // real one, at 30 Hz, would).
    for (double dt : {-0.4, 0.0, 0.4}) traj.push_back({frame->timestamp + dt, robot->trueRgbdPose()});
  }
  fs::create_directories(s.map);
  BSVR_ASSERT(io::writeTumTrajectory(s.map / "trajectory.txt", traj).ok(), "trajectory");
  return s;
}

TEST(MarkerMap, SmallRecordingEndToEndWithUnknownIds) {
  const SmallRecording s = captureSmallRecording();
  MarkerMapOptions o;
  o.source = MarkerSource::Both;
  o.rgbdFrameStride = 1;
  for (const auto& m : officeMarkers())
    if (m.id != 9) o.expectedIds.push_back(m.id);  // 9 is on the floor but not expected
  core::SilentProgress progress;
  auto r = mapMarkers(s.map, s.rec, o, progress);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->panoramas, 3u);
  EXPECT_EQ(r->frames, 3u);
  EXPECT_EQ(r->panoramasWithMarkers, 3u);
  ASSERT_EQ(r->unknownIds, std::vector<int>{9});
  bool warned = false;
  for (const auto& w : r->warnings) warned |= w.find("unknown marker ids") != std::string::npos && w.find('9') != std::string::npos;
  EXPECT_TRUE(warned);
  std::vector<int> visible;
  for (const auto& m : r->markers) {
    EXPECT_NE(m.id, 9);
    visible.push_back(m.id);
  }
  const MarkerEvaluation ev = evaluateMarkers(r->markers, officeMarkers(), visible);
  EXPECT_TRUE(ev.falseIds.empty());
  for (int id : {11, 7, 6, 8, 10}) {
    const auto* e = [&]() -> const MarkerEstimate* {
      for (const auto& m : r->markers)
        if (m.id == id) return &m;
      return nullptr;
    }();
    ASSERT_NE(e, nullptr) << "marker " << id << " not mapped";
    const MarkerErrorEntry& en = *std::find_if(ev.entries.begin(), ev.entries.end(), [&](const auto& x) { return x.id == id; });
    EXPECT_LT(en.positionError, 0.02) << "marker " << id;
    EXPECT_LT(en.yawErrorDeg, 1.0) << "marker " << id;
    EXPECT_EQ(e->source, "panorama");
    EXPECT_TRUE(e->floorSnapped);
  }
}

TEST(MarkerMap, BadBundleOrOptionsAreErrors) {
  const fs::path dir = test::scratchDir();
  core::SilentProgress progress;
  MarkerMapOptions o;
  auto r = mapMarkers(dir / "no-map", dir / "no-rec", o, progress);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("trajectory.txt"), std::string::npos) << r.message();
  o.detector.dictionary = "DICT_BOGUS";
  auto r2 = mapMarkers(dir / "no-map", dir / "no-rec", o, progress);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.message().find("DICT_BOGUS"), std::string::npos) << r2.message();
  EXPECT_FALSE(parseMarkerSource("lidar"));
  EXPECT_EQ(*parseMarkerSource("rgbd"), MarkerSource::Rgbd);
}

}  // namespace
}  // namespace bsvr::mapping
