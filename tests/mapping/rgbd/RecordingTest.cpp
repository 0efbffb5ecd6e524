#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <numbers>

#include "TestSupport.h"
#include "bsvr/io/Image.h"
#include "bsvr/mapping/capture/RecordingWriter.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/Features.h"
#include "bsvr/mapping/rgbd/FloorDetector.h"
#include "bsvr/mapping/rgbd/Recording.h"

namespace bsvr::mapping {
namespace {
namespace fs = std::filesystem;

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

core::ImageU8 colour(int w, int h, std::uint8_t v) { return core::ImageU8(w, h, 3, v); }

core::DepthImage16 depthPng(int w, int h, double metres) {
  return core::DepthImage16::fromMetres(core::ImageF(w, h, 1, static_cast<float>(metres)), 5000.0);
}

// A small TUM folder: 3 rgb + 3 depth frames 64x48, one rgb entry out of order, one without depth,
// ground truth at 100 Hz.
fs::path writeTumFolder(const fs::path& root, const std::string& name) {
  const fs::path dir = root / name;
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth maps\n";
  const double times[] = {10.0, 10.1, 10.2};
  for (int i = 0; i < 3; ++i) {
    const std::string t = fmt::format("{:.6f}", times[i]);
    EXPECT_TRUE(io::writePng(colour(64, 48, static_cast<std::uint8_t>(50 * i)), dir / "rgb" / (t + ".png")).ok());
    EXPECT_TRUE(io::writeDepthPng(depthPng(64, 48, 1.0 + i), dir / "depth" / (t + ".png")).ok());
    rgb += fmt::format("{} rgb/{}.png\n", t, t);
    depth += fmt::format("{:.6f} depth/{}.png\n", times[i] + 0.004, t);
  }
  rgb += "10.050000 rgb/10.000000.png\n";  // out of order
  rgb += "11.000000 rgb/10.000000.png\n";  // no depth near 11.0
  writeText(dir / "rgb.txt", rgb);
  writeText(dir / "depth.txt", depth);
  std::string gt = "# ground truth\n";
  for (int i = 0; i <= 25; ++i) gt += fmt::format("{:.4f} {} 0 1.5 0 0 0 1\n", 9.99 + 0.01 * i, 0.01 * i);
  writeText(dir / "groundtruth.txt", gt);
  return dir;
}

TEST(Recording, OpensATumFolder) {
  const fs::path dir = writeTumFolder(test::scratchDir(), "rgbd_dataset_freiburg3_small");
  auto rec = openRecording(dir);
  ASSERT_TRUE(rec.ok()) << rec.message();
  ASSERT_EQ(rec->frames.size(), 3u);
  EXPECT_EQ(rec->intrinsicsSource, "TUM freiburg3 (folder name)");
  EXPECT_DOUBLE_EQ(rec->intrinsics.fx, 535.4);
  EXPECT_TRUE(rec->intrinsics.distortion.isZero());
  EXPECT_DOUBLE_EQ(rec->depthUnitsPerMetre, 5000.0);
  EXPECT_FALSE(rec->hasCalibration);
  EXPECT_FALSE(rec->hasOdometry);
  EXPECT_FALSE(rec->gridYaml);
  ASSERT_TRUE(rec->hasGroundTruth);
  for (std::size_t i = 0; i < 3; ++i) {
    const RecordingFrame& f = rec->frames[i];
    EXPECT_EQ(f.index, i);
    EXPECT_NEAR(f.timestamp, 10.0 + 0.1 * i, 1e-9);
    EXPECT_EQ(f.depth.filename().string(), fmt::format("{:.6f}.png", 10.0 + 0.1 * i));
    ASSERT_TRUE(f.groundTruthCamera);
    // Ground truth at 9.99 + 0.01 k: the nearest line to t = 10 + 0.1 i has tx = 0.01 (1 + 10 i).
    EXPECT_NEAR(f.groundTruthCamera->translation().x, 0.01 * (1 + 10 * i), 1e-9);
  }
  ASSERT_EQ(rec->warnings.size(), 2u);
  EXPECT_NE(rec->warnings[0].find("rgb.txt: 1 entry with a timestamp not after"), std::string::npos)
      << rec->warnings[0];
  EXPECT_NE(rec->warnings[1].find("1 of 4 images have no depth"), std::string::npos) << rec->warnings[1];

  // Intrinsics precedence: --intrinsics beats the folder name.
  RecordingOptions o;
  o.intrinsics = core::CameraIntrinsics::pinhole(64, 48, 50, 50, 31.5, 23.5);
  auto withK = openRecording(dir, o);
  ASSERT_TRUE(withK.ok()) << withK.message();
  EXPECT_EQ(withK->intrinsicsSource, "--intrinsics");
  auto frame = loadFrame(*withK, withK->frames[1]);
  ASSERT_TRUE(frame.ok()) << frame.message();
  EXPECT_EQ(frame->rgb.channels, 3);
  EXPECT_EQ(frame->rgb.at(3, 3, 1), 50);
  EXPECT_NEAR(frame->depth.at(10, 10), 2.0f, 1e-4);
  // The folder-name intrinsics are for 640x480; a 64x48 frame does not fit them.
  auto mismatch = loadFrame(*rec, rec->frames[0]);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.message().find("intrinsics (TUM freiburg3 (folder name)) are for 640x480"), std::string::npos)
      << mismatch.message();

  // --intrinsics without a size takes the first frame's.
  RecordingOptions noSize;
  noSize.intrinsics = core::CameraIntrinsics::pinhole(0, 0, 50, 50, 31.5, 23.5);
  auto sized = openRecording(dir, noSize);
  ASSERT_TRUE(sized.ok()) << sized.message();
  EXPECT_EQ(sized->intrinsics.width, 64);
  EXPECT_EQ(sized->intrinsics.height, 48);
}

TEST(Recording, NoIntrinsicsIsAnError) {
  const fs::path dir = writeTumFolder(test::scratchDir(), "my_sequence");
  auto rec = openRecording(dir);
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.message().find("no intrinsics: pass --intrinsics fx,fy,cx,cy"), std::string::npos) << rec.message();
}

TEST(Recording, MalformedListLineNamesFileAndLine) {
  const fs::path dir = writeTumFolder(test::scratchDir(), "rgbd_dataset_freiburg1_bad");
  std::ofstream(dir / "rgb.txt", std::ios::app) << "12.x rgb/oops.png\n";
  auto rec = openRecording(dir);
  ASSERT_FALSE(rec.ok());
  EXPECT_NE(rec.message().find("rgb.txt: line 8: timestamp '12.x' is not a number"), std::string::npos)
      << rec.message();
  EXPECT_FALSE(openRecording(test::scratchDir() / "nothing").ok());
}

TEST(Recording, MissingDepthFileFailsThatFrameOnly) {
  const fs::path dir = writeTumFolder(test::scratchDir(), "rgbd_dataset_freiburg1_missing");
  fs::remove(dir / "depth" / "10.100000.png");
  RecordingOptions o;
  o.intrinsics = core::CameraIntrinsics::pinhole(64, 48, 50, 50, 31.5, 23.5);
  auto rec = openRecording(dir, o);
  ASSERT_TRUE(rec.ok()) << rec.message();
  EXPECT_TRUE(loadFrame(*rec, rec->frames[0]).ok());
  auto bad = loadFrame(*rec, rec->frames[1]);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("10.100000.png: file not found"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("depth"), std::string::npos) << bad.message();
  EXPECT_TRUE(loadFrame(*rec, rec->frames[2]).ok());
}

TEST(Recording, RgbDepthSizeMismatchNamesBothFiles) {
  const fs::path dir = writeTumFolder(test::scratchDir(), "rgbd_dataset_freiburg1_sizes");
  ASSERT_TRUE(io::writeDepthPng(depthPng(32, 24, 1.0), dir / "depth" / "10.200000.png").ok());
  RecordingOptions o;
  o.intrinsics = core::CameraIntrinsics::pinhole(64, 48, 50, 50, 31.5, 23.5);
  auto rec = openRecording(dir, o);
  ASSERT_TRUE(rec.ok()) << rec.message();
  auto bad = loadFrame(*rec, rec->frames[2]);
  ASSERT_FALSE(bad.ok());
  const std::string rgbFile = (dir / "rgb" / "10.200000.png").string();
  const std::string depthFile = (dir / "depth" / "10.200000.png").string();
  EXPECT_NE(bad.message().find(rgbFile + " is 64x48 but " + depthFile + " is 32x24"), std::string::npos)
      << bad.message();
}

TEST(Recording, ParsesIntrinsicsText) {
  auto k = parseIntrinsics("517.3, 516.5,318.6,255.3", 640, 480);
  ASSERT_TRUE(k.ok()) << k.message();
  EXPECT_DOUBLE_EQ(k->cy, 255.3);
  EXPECT_EQ(k->width, 640);
  EXPECT_TRUE(k->distortion.isZero());
  auto d = parseIntrinsics("517.3,516.5,318.6,255.3,0.2624,-0.9531,-0.0054,0.0026,1.1633", 640, 480);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_DOUBLE_EQ(d->distortion.k3, 1.1633);
  EXPECT_DOUBLE_EQ(d->distortion.p1, -0.0054);
  auto bad = parseIntrinsics("517.3,516.5,abc,255.3", 640, 480);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("cx 'abc' is not a number"), std::string::npos) << bad.message();
  EXPECT_FALSE(parseIntrinsics("517.3,516.5,318.6", 640, 480).ok());
  EXPECT_FALSE(parseIntrinsics("-1,516.5,318.6,255.3", 640, 480).ok());
  // An unknown size (0 x 0) is left for openRecording(); a half-given one is an error.
  auto unknown = parseIntrinsics("517.3,516.5,318.6,255.3", 0, 0);
  ASSERT_TRUE(unknown) << unknown.message();
  EXPECT_EQ(unknown->width, 0);
  EXPECT_FALSE(parseIntrinsics("517.3,516.5,318.6,255.3", 640, 0).ok());
}

TEST(Recording, TumIntrinsicsForNames) {
  auto fr1 = tumIntrinsicsForName("rgbd_dataset_freiburg1_rpy");
  ASSERT_TRUE(fr1);
  EXPECT_DOUBLE_EQ(fr1->fx, 517.3);
  EXPECT_DOUBLE_EQ(fr1->distortion.k1, 0.2624);
  auto fr2 = tumIntrinsicsForName("rgbd_dataset_freiburg2_pioneer_360");
  ASSERT_TRUE(fr2);
  EXPECT_DOUBLE_EQ(fr2->cx, 325.1);
  EXPECT_DOUBLE_EQ(fr2->distortion.k3, 0.9172);
  EXPECT_FALSE(tumIntrinsicsForName("office_run_3"));
}

// calibration.json as RecordingWriter writes it reads back exactly; the lists written by the capture
// side (odometry.txt per RGB frame, groundtruth.txt, panoramas.txt) attach to the right frames.
TEST(Recording, CaptureRecordingRoundTrip) {
  const fs::path dir = test::scratchDir() / "rec";
  auto writer = RecordingWriter::create(dir);
  ASSERT_TRUE(writer.ok()) << writer.message();
  core::PlatformCalibration cal;
  cal.rgbd = core::CameraIntrinsics::pinhole(64, 48, 55.5, 56.25, 31.75, 23.5);
  cal.rgbd.distortion = {0.1, -0.2, 0.001, -0.002, 0.05, 0.01, -0.02, 0.003};
  cal.rgbdMount = core::Pose::fromEulerZYX(0.1, 0.2, -0.3, {0.12, -0.03, 0.55});
  cal.panoramaMount = core::Pose::fromEulerZYX(-1.0, 0.0, 0.0, {0.0, 0.0, 1.1});
  core::LaserScan front;
  front.sensor = "front";
  front.mount = core::Pose::fromXYYaw(0.15, 0.0, 0.0, 0.25);
  front.angleMin = -2.3;
  front.angleIncrement = 0.0043;
  front.rangeMin = 0.06;
  front.rangeMax = 25.0;
  core::LaserScan rear = front;
  rear.sensor = "rear";
  rear.mount = core::Pose::fromXYYaw(-0.15, 0.0, std::numbers::pi, 0.25);
  cal.lasers = {front, rear};
  cal.maxSpeed = 0.45;
  cal.maxTurnRate = 0.8;
  cal.depthUnitsPerMetre = 1000.0;
  cal.rgbdTilt = {true, -0.3, 0.8, 0.5, 0.0015};
  ASSERT_TRUE((*writer)->writeCalibration(cal).ok());
  std::vector<core::Pose> odo, truth;
  // The camera is on a tilt unit: frame i is read at tilt 0.1 i and truly at 0.1 i + 0.001.
  for (int i = 0; i < 4; ++i) {
    core::RgbdFrame f;
    f.timestamp = 0.5 + i / 30.0;
    f.rgb = colour(64, 48, static_cast<std::uint8_t>(10 * i));
    f.depth = core::ImageF(64, 48, 1, 1.25f + 0.25f * i);
    f.tilt = 0.1 * i;
    odo.push_back(core::Pose::fromXYYaw(1.0 + 0.1 * i, 2.0, 0.05 * i));
    truth.push_back(core::Pose::fromXYYaw(1.02 + 0.1 * i, 2.01, 0.05 * i + 0.01));
    ASSERT_TRUE(
        (*writer)->addRgbd(f, odo.back(), truth.back(), cal.rgbdMount, cal.depthUnitsPerMetre, 0.1 * i + 0.001).ok());
  }
  core::Panorama pano;
  pano.timestamp = 0.5;
  pano.image = colour(32, 16, 200);
  ASSERT_TRUE((*writer)->addPanorama(pano, odo.front()).ok());
  writer->reset();
  writeText(dir / "grid.yaml", "image: grid.pgm\nresolution: 0.05\n");

  auto back = readCalibrationJson(dir / "calibration.json");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->rgbd.width, 64);
  EXPECT_EQ(back->rgbd.height, 48);
  EXPECT_EQ(back->rgbd.fx, cal.rgbd.fx);
  EXPECT_EQ(back->rgbd.fy, cal.rgbd.fy);
  EXPECT_EQ(back->rgbd.cx, cal.rgbd.cx);
  EXPECT_EQ(back->rgbd.cy, cal.rgbd.cy);
  EXPECT_EQ(back->rgbd.distortion.toOpenCvOrder(), cal.rgbd.distortion.toOpenCvOrder());
  EXPECT_LT(core::Pose::translationDistance(back->rgbdMount, cal.rgbdMount), 1e-12);
  EXPECT_LT(core::Pose::rotationAngle(back->rgbdMount, cal.rgbdMount), 1e-9);
  EXPECT_LT(core::Pose::translationDistance(back->panoramaMount, cal.panoramaMount), 1e-12);
  EXPECT_LT(core::Pose::rotationAngle(back->panoramaMount, cal.panoramaMount), 1e-9);
  ASSERT_EQ(back->lasers.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const core::LaserScan &a = back->lasers[i], &b = cal.lasers[i];
    EXPECT_EQ(a.sensor, b.sensor);
    EXPECT_LT(core::Pose::translationDistance(a.mount, b.mount), 1e-12);
    EXPECT_LT(core::Pose::rotationAngle(a.mount, b.mount), 1e-9);
    EXPECT_EQ(a.angleMin, b.angleMin);
    EXPECT_EQ(a.angleIncrement, b.angleIncrement);
    EXPECT_EQ(a.rangeMin, b.rangeMin);
    EXPECT_EQ(a.rangeMax, b.rangeMax);
    EXPECT_TRUE(a.ranges.empty());
  }
  EXPECT_EQ(back->maxSpeed, 0.45);
  EXPECT_EQ(back->maxTurnRate, 0.8);
  EXPECT_EQ(back->depthUnitsPerMetre, 1000.0);
  EXPECT_TRUE(back->rgbdTilt.present);
  EXPECT_EQ(back->rgbdTilt.min, -0.3);
  EXPECT_EQ(back->rgbdTilt.max, 0.8);
  EXPECT_EQ(back->rgbdTilt.rate, 0.5);
  EXPECT_EQ(back->rgbdTilt.encoderStep, 0.0015);

  auto rec = openRecording(dir);
  ASSERT_TRUE(rec.ok()) << rec.message();
  EXPECT_EQ(rec->intrinsicsSource, "calibration.json");
  EXPECT_TRUE(rec->hasCalibration);
  EXPECT_TRUE(rec->hasOdometry);
  EXPECT_TRUE(rec->hasGroundTruth);
  EXPECT_TRUE(rec->warnings.empty()) << rec->warnings.front();
  ASSERT_TRUE(rec->gridYaml);
  EXPECT_DOUBLE_EQ(rec->depthUnitsPerMetre, 1000.0);
  EXPECT_LT(core::Pose::rotationAngle(rec->cameraMount, cal.rgbdMount), 1e-9);
  ASSERT_EQ(rec->frames.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const RecordingFrame& f = rec->frames[i];
    ASSERT_TRUE(f.odometryBase && f.groundTruthCamera);
    EXPECT_LT(core::Pose::translationDistance(*f.odometryBase, odo[i]), 1e-5);
    // Ground truth is the camera at its true tilt; the mapper's mount is at the reading.
    const core::Pose trueCamera = truth[i] * core::tiltedMount(cal.rgbdMount, 0.1 * i + 0.001);
    EXPECT_LT(core::Pose::translationDistance(*f.groundTruthCamera, trueCamera), 1e-5);
    EXPECT_LT(core::Pose::rotationAngle(*f.groundTruthCamera, trueCamera), 1e-6);
    ASSERT_TRUE(f.cameraTilt);
    EXPECT_NEAR(*f.cameraTilt, 0.1 * i, 1e-9);
    EXPECT_LT(core::Pose::rotationAngle(rec->mountAt(f), core::tiltedMount(cal.rgbdMount, 0.1 * i)), 1e-6);
    if (i > 0) EXPECT_NEAR(core::Pose::rotationAngle(rec->mountAt(f), cal.rgbdMount), 0.1 * i, 1e-6);
    auto loaded = loadFrame(*rec, f);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    EXPECT_NEAR(loaded->depth.at(5, 5), 1.25 + 0.25 * i, 1e-3);  // 1000 units per metre
    EXPECT_EQ(loaded->rgb.at(5, 5, 2), 10 * i);
  }
  ASSERT_EQ(rec->panoramas.size(), 1u);
  EXPECT_EQ(rec->panoramas[0].image, dir / "panoramas" / "0.500000.png");
  EXPECT_LT(core::Pose::translationDistance(rec->panoramas[0].estimatedBase, odo[0]), 1e-5);

  EXPECT_TRUE(rec->hasCameraTilt);
  EXPECT_TRUE(rec->cameraTiltUnit.present);
  // A tilt that is not a number is named with its file and timestamp.
  {
    std::ifstream tin(dir / "camera_tilt.txt");
    std::string tilts((std::istreambuf_iterator<char>(tin)), std::istreambuf_iterator<char>());
    const auto at = tilts.find("0.200000000");
    ASSERT_NE(at, std::string::npos) << tilts;
    writeText(dir / "camera_tilt.txt", tilts.substr(0, at) + "up" + tilts.substr(at + 11));
    auto bad = openRecording(dir);
    ASSERT_FALSE(bad.ok());
    EXPECT_NE(bad.message().find("camera_tilt.txt: entry at t = 0.566667: tilt 'up' is not an angle"), std::string::npos)
        << bad.message();
    writeText(dir / "camera_tilt.txt", tilts);
  }

  // A tilt unit whose travel is inverted, or a field that is not a number, is named.
  {
    std::ifstream cin(dir / "calibration.json");
    const std::string good((std::istreambuf_iterator<char>(cin)), std::istreambuf_iterator<char>());
    nlohmann::json j = nlohmann::json::parse(good);
    j["rgbd"]["tilt_unit"]["min_rad"] = 1.0;
    writeText(dir / "calibration.json", j.dump(2));
    auto inverted = readCalibrationJson(dir / "calibration.json");
    ASSERT_FALSE(inverted.ok());
    EXPECT_NE(inverted.message().find("rgbd.tilt_unit needs min_rad <= max_rad"), std::string::npos)
        << inverted.message();
    j["rgbd"]["tilt_unit"]["min_rad"] = "low";
    writeText(dir / "calibration.json", j.dump(2));
    auto text = readCalibrationJson(dir / "calibration.json");
    ASSERT_FALSE(text.ok());
    EXPECT_NE(text.message().find("rgbd.tilt_unit.min_rad"), std::string::npos) << text.message();
    writeText(dir / "calibration.json", good);
  }

  // A broken field is named.
  std::ifstream in(dir / "calibration.json");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("\"max_speed_mps\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "\"max_speed\"");
  writeText(dir / "calibration.json", text);
  auto broken = readCalibrationJson(dir / "calibration.json");
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.message().find("limits.max_speed_mps is missing"), std::string::npos) << broken.message();
  EXPECT_FALSE(openRecording(dir).ok());
}

// The real TUM fr1_rpy subset: 50 frames, fr1 intrinsics from the folder name, ground truth for
// every frame, and floor detection on the frames where the hand-held camera sees the floor.
TEST(Recording, TumFreiburg1Rpy) {
  BSVR_REQUIRE_EXTERNAL("tum/rgbd_dataset_freiburg1_rpy/rgb.txt");
  const fs::path dir = test::externalDataDir() / "tum/rgbd_dataset_freiburg1_rpy";
  auto rec = openRecording(dir);
  ASSERT_TRUE(rec.ok()) << rec.message();
  EXPECT_EQ(rec->frames.size(), 50u);
  EXPECT_EQ(rec->intrinsicsSource, "TUM freiburg1 (folder name)");
  EXPECT_DOUBLE_EQ(rec->intrinsics.fx, 517.3);
  EXPECT_DOUBLE_EQ(rec->intrinsics.distortion.k3, 1.1633);
  EXPECT_TRUE(rec->hasGroundTruth);
  EXPECT_FALSE(rec->hasOdometry);
  for (const RecordingFrame& f : rec->frames) EXPECT_TRUE(f.groundTruthCamera) << f.timestamp;

  // Verified on this subset: the largest horizontal plane is a table top 0.76-0.85 m below the camera
  // in 44 frames and the floor (1.46-1.51 m; the mocap's z, 1.52-1.57 m, is the camera's height over
  // the mocap origin) in frames 13-18. With the height prior the floor is found in 14 frames (9-22).
  int horizontal = 0, floors = 0;
  double prepMs = 0.0, floorMs = 0.0, featureMs = 0.0;
  std::size_t featureCount = 0;
  std::string hs;
  for (const RecordingFrame& f : rec->frames) {
    auto loaded = loadFrame(*rec, f);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    const auto t0 = std::chrono::steady_clock::now();
    const DepthFrame depth = prepareDepthFrame(loaded->depth, rec->intrinsics);
    prepMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_GT(depth.usableCount, 50000u);
    // The mocap's z is up: its up in the camera frame is the prior a mount would give (the sequence's
    // ground truth here, not something the mapper may use).
    const double camZ = f.groundTruthCamera->translation().z;
    FloorDetectorOptions o;
    o.expectedUp = f.groundTruthCamera->inverse().rotate(glm::dvec3(0, 0, 1));
    const auto t1 = std::chrono::steady_clock::now();
    auto plane = detectFloor(depth, o);
    const auto t2 = std::chrono::steady_clock::now();
    featureCount += extractFeatures(loaded->rgb, depth).size();
    floorMs += std::chrono::duration<double, std::milli>(t2 - t1).count();
    featureMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
    if (plane) {
      ++horizontal;
      const bool table = plane->distance > 0.7 && plane->distance < 0.9;
      const bool floor = std::abs(plane->distance - camZ) < 0.1;
      EXPECT_TRUE(table || floor) << "frame " << f.index << ": plane " << plane->distance << " m below";
      EXPECT_LT(plane->rmsDistance, 0.012);
    }
    o.expectedHeight = camZ;
    if (auto plane = detectFloor(depth, o)) {
      ++floors;
      hs += fmt::format(" {}:{:.3f}", f.index, plane->distance);
      EXPECT_NEAR(plane->distance, camZ, 0.1) << "frame " << f.index;
    }
  }
  const double n = static_cast<double>(rec->frames.size());
  std::printf("[ fr1_rpy ] horizontal plane in %d of %zu frames, floor (height prior) in %d:%s\n", horizontal,
              rec->frames.size(), floors, hs.c_str());
  std::printf("[ fr1_rpy ] per frame: prepareDepthFrame %.2f ms, detectFloor %.2f ms, extractFeatures %.2f ms (%.0f "
              "features with depth)\n",
              prepMs / n, floorMs / n, featureMs / n, featureCount / n);
  EXPECT_GT(featureCount / n, 200.0);
  EXPECT_EQ(horizontal, 50);
  EXPECT_GE(floors, 10);
}

}  // namespace
}  // namespace bsvr::mapping
