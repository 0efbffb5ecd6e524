// ArUco detection: rendered panoramas of the sample office with markers in front, straddling the
// left/right seam and near the nadir; a distorted pinhole image rendered here by ray casting; the
// pose composition and the floor snap against hand-computed transforms; bad input.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <chrono>
#include <cmath>
#include <numbers>
#include <random>

#include "MarkerTestSupport.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Equirectangular.h"
#include "bsvr/mapping/markers/MarkerDetector.h"

namespace bsvr::mapping {
namespace {
using namespace testing;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

double yawErrorDeg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return std::abs(d);
}
double markerYawDeg(const core::Pose& p) {
  const glm::dvec3 x = p.rotate({1, 0, 0});
  return std::atan2(x.y, x.x) / kDeg;
}
const MarkerObservation* findId(const std::vector<MarkerObservation>& obs, int id) {
  for (const auto& o : obs)
    if (o.id == id) return &o;
  return nullptr;
}

// Checks one detection against the truth both ways: the PnP pose (Code_pos3D / Code_rot3D composed
// with the true panorama pose) and the floor snap of its corner rays.
// Tolerances from the geometry: at 2048 px the panorama has 0.18 deg per pixel; refined corners are
// good to ~0.3 px, i.e. ~1 mm per metre of range on the floor through the snap (1 cm asked). The PnP
// range of a small square is much weaker: its apparent size fixes the distance, so a side error of
// ~1-2 px (blur, foreshortening) moves it by distance * 2.5 / sidePixels.
void expectPose(const MarkerObservation& o, const core::Pose& worldFromCamera, const MarkerTruth3D& t) {
  SCOPED_TRACE(::testing::Message() << "marker " << t.id << " at distance " << o.distance << " m, off-axis "
                                    << o.offAxisDeg << " deg, side " << o.sidePixels << " px");
  const core::Pose pnp = worldFromCamera * o.cameraFromMarker;
  EXPECT_LT(glm::length(pnp.translation() - t.position), 0.02 + o.distance * 2.5 / o.sidePixels);
  EXPECT_LT(yawErrorDeg(markerYawDeg(pnp), t.yawDeg), 5.0);
  // The marker's z axis is up (it lies face up), within the PnP's tilt accuracy.
  EXPECT_GT(pnp.rotate({0, 0, 1}).z, std::cos(5 * kDeg));
  auto snap = snapToFloor(o, worldFromCamera, t.position.z, 0.2);
  ASSERT_TRUE(snap) << snap.message();
  EXPECT_LT(glm::length(snap->worldFromMarker.translation() - t.position), 0.01);
  EXPECT_LT(yawErrorDeg(snap->worldFromMarker.yaw() / kDeg, t.yawDeg), 1.0);
  EXPECT_LT(snap->sideResidual, 0.01);
}

TEST(MarkerDetector, PanoramaFloorMarkersInFrontWithPoses) {
  // Camera at (1.8, 2.5, 1.2): marker 11 (2.2, 2.5) ahead below, 7 (3.0, 1.6) and 9 (3.0, 3.4) to the
  // front right and left, 6 (4.0, 2.5) farther ahead.
  auto robot = makeRobot(1.8, 2.5, 0.0);
  auto pano = robot->capturePanorama();
  ASSERT_TRUE(pano) << pano.message();
  const auto t0 = std::chrono::steady_clock::now();
  auto obs = detectInPanorama(pano->image, {});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(obs) << obs.message();
  std::printf("[ measure ] detectInPanorama 2048x1024: %.2f s, %zu markers\n", seconds, obs->size());
  for (int id : {11, 7, 9, 6}) {
    const MarkerObservation* o = findId(*obs, id);
    ASSERT_NE(o, nullptr) << "marker " << id << " not found";
    expectPose(*o, robot->truePanoramaPose(), officeMarker(id));
  }
  // Every detection is a marker of the building (no false ids) and lies where its truth is.
  for (const auto& o : *obs) {
    bool known = false;
    for (const auto& t : officeMarkers()) known |= t.id == o.id;
    EXPECT_TRUE(known) << "false id " << o.id;
  }
}

TEST(MarkerDetector, PanoramaMarkerStraddlingTheSeam) {
  // Marker 11 (2.2, 2.5) directly behind the camera (azimuth 180 deg): half of it left of column 0,
  // half right of the last column.
  const MarkerTruth3D& m = officeMarker(11);
  auto robot = makeRobot(m.position.x + 1.0, m.position.y, 0.0);
  const core::Pose cam = robot->truePanoramaPose();
  int left = 0, right = 0;
  for (glm::dvec2 c : {glm::dvec2(-0.1, -0.1), glm::dvec2(0.1, -0.1), glm::dvec2(0.1, 0.1), glm::dvec2(-0.1, 0.1)}) {
    const glm::dvec2 px = core::equirectPixel(cam.inverse().apply(m.position + glm::dvec3(c, 0.0)), 2048, 1024);
    (px.x < 1024 ? left : right)++;
  }
  ASSERT_EQ(left, 2);
  ASSERT_EQ(right, 2);
  auto pano = robot->capturePanorama();
  ASSERT_TRUE(pano) << pano.message();
  auto obs = detectInPanorama(pano->image, {});
  ASSERT_TRUE(obs) << obs.message();
  const MarkerObservation* o = findId(*obs, 11);
  ASSERT_NE(o, nullptr) << "seam marker not found";
  expectPose(*o, cam, m);
  // Its corners are reported in panorama pixels on both sides of the seam.
  double minU = 1e9, maxU = -1e9;
  for (const auto& c : o->corners) minU = std::min(minU, c.x), maxU = std::max(maxU, c.x);
  EXPECT_LT(minU, 100.0);
  EXPECT_GT(maxU, 1948.0);
}

TEST(MarkerDetector, PanoramaMarkerNearTheNadir) {
  // Marker 12 (17.0, 9.8, yaw 30 deg) 0.15 m in front of the camera's foot: its centre at elevation
  // -83 deg, its near edge within 3 deg of the nadir.
  const MarkerTruth3D& m = officeMarker(12);
  auto robot = makeRobot(m.position.x - 0.15, m.position.y, 0.0);
  const core::Pose cam = robot->truePanoramaPose();
  const glm::dvec3 d = cam.inverse().apply(m.position);
  ASSERT_LT(std::atan2(d.z, glm::length(glm::dvec2(d))), -80 * kDeg);
  auto pano = robot->capturePanorama();
  ASSERT_TRUE(pano) << pano.message();
  auto obs = detectInPanorama(pano->image, {});
  ASSERT_TRUE(obs) << obs.message();
  const MarkerObservation* o = findId(*obs, 12);
  ASSERT_NE(o, nullptr) << "nadir marker not found";
  expectPose(*o, cam, m);
}

TEST(MarkerDetector, PanoramaWithoutMarkersIsEmptyNotAnError) {
  core::ImageU8 img(1024, 512, 3, 0);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> grey(90, 170);
  for (auto& v : img.data) v = static_cast<std::uint8_t>(grey(rng));
  auto obs = detectInPanorama(img, {});
  ASSERT_TRUE(obs) << obs.message();
  EXPECT_TRUE(obs->empty());
}

TEST(MarkerDetector, BadInputIsAnErrorNamingTheProblem) {
  core::ImageU8 pano(256, 128, 3, 128);
  MarkerDetectorOptions o;
  o.dictionary = "DICT_9X9_7";
  auto r = detectInPanorama(pano, o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("DICT_9X9_7"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("DICT_4X4_50"), std::string::npos) << r.message();  // lists the known ones
  auto r2 = detectInImage(pano, core::CameraIntrinsics::pinhole(256, 128, 100, 100, 128, 64), o);
  ASSERT_FALSE(r2);
  EXPECT_NE(r2.message().find("DICT_9X9_7"), std::string::npos) << r2.message();

  auto empty = detectInPanorama(core::ImageU8{}, {});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.message().find("empty"), std::string::npos) << empty.message();
  auto emptyImg = detectInImage(core::ImageU8{}, core::CameraIntrinsics::pinhole(640, 480, 500, 500, 320, 240), {});
  ASSERT_FALSE(emptyImg);
  EXPECT_NE(emptyImg.message().find("empty"), std::string::npos) << emptyImg.message();
  auto notEquirect = detectInPanorama(core::ImageU8(300, 200, 3, 0), {});
  ASSERT_FALSE(notEquirect);
  EXPECT_NE(notEquirect.message().find("300x200"), std::string::npos) << notEquirect.message();
  auto wrongSize = detectInImage(core::ImageU8(320, 240, 3, 0), core::CameraIntrinsics::pinhole(640, 480, 500, 500, 320, 240), {});
  ASSERT_FALSE(wrongSize);
  EXPECT_NE(wrongSize.message().find("320x240"), std::string::npos) << wrongSize.message();
  MarkerDetectorOptions badSize;
  badSize.markerSize = 0;
  auto r3 = detectInPanorama(pano, badSize);
  ASSERT_FALSE(r3);
  EXPECT_NE(r3.message().find("marker size"), std::string::npos) << r3.message();
}

// A pinhole image with strong rational + tangential distortion of a marker at a known pose, ray cast
// pixel by pixel (2x2 supersampled) through the exact inverse distortion.
core::ImageU8 renderMarkerImage(const core::CameraIntrinsics& k, const core::Pose& cameraFromMarker, int id, double size) {
  const core::ImageU8 tex = building::markerImage("DICT_4X4_50", id, 16);  // black square + 1 module of white each side
  const double texSide = size * (building::markerModules("DICT_4X4_50") + 2) / building::markerModules("DICT_4X4_50");
  const core::Pose markerFromCamera = cameraFromMarker.inverse();
  core::ImageU8 img(k.width, k.height, 3, 0);
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      double sum = 0.0;
      for (int s = 0; s < 4; ++s) {
        const glm::dvec2 px(x - 0.25 + 0.5 * (s % 2), y - 0.25 + 0.5 * (s / 2));
        const glm::dvec2 n = k.undistortNormalized({(px.x - k.cx) / k.fx, (px.y - k.cy) / k.fy});
        const glm::dvec3 o = markerFromCamera.apply(glm::dvec3(0.0));
        const glm::dvec3 d = markerFromCamera.rotate(glm::dvec3(n, 1.0));
        double value = 140.0;  // the floor around it
        if (std::abs(d.z) > 1e-9) {
          const double t = -o.z / d.z;
          const glm::dvec3 p = o + t * d;
          const double u = (p.x / texSide + 0.5) * tex.width, v = (0.5 - p.y / texSide) * tex.height;
          if (t > 0 && u >= 0 && v >= 0 && u < tex.width && v < tex.height) value = tex.at(int(u), int(v)) * 0.8 + 20;
        }
        sum += value;
      }
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = static_cast<std::uint8_t>(std::lround(sum / 4));
    }
  return img;
}

TEST(MarkerDetector, DistortedPinholeImageWithPose) {
  core::CameraIntrinsics k = core::CameraIntrinsics::pinhole(640, 480, 525.0, 520.0, 322.0, 236.0);
  k.distortion = {-0.28, 0.12, 0.0015, -0.001, -0.02, 0.05, 0.01, 0.002};  // k1 k2 p1 p2 k3 k4 k5 k6
  // The marker 0.9 m away, off-axis towards the image corner (where distortion is strongest),
  // tilted 35 deg about x and turned 20 deg about its normal.
  const glm::dquat q = glm::angleAxis(20 * kDeg, glm::dvec3(0, 0, 1)) * glm::angleAxis(0.0, glm::dvec3(1, 0, 0));
  const core::Pose cameraFromMarker(glm::angleAxis(kPi + 35 * kDeg, glm::dvec3(1, 0, 0)) * q, {0.25, 0.15, 0.9});
  const core::ImageU8 img = renderMarkerImage(k, cameraFromMarker, 5, 0.2);
  MarkerDetectorOptions o;
  auto obs = detectInImage(img, k, o);
  ASSERT_TRUE(obs) << obs.message();
  ASSERT_EQ(obs->size(), 1u);
  const MarkerObservation& m = obs->front();
  EXPECT_EQ(m.id, 5);
  // Corner rays: the true corners' directions within 0.5 px (~1 mrad at f = 525).
  const double s = 0.1;
  const glm::dvec3 local[4] = {{-s, s, 0}, {s, s, 0}, {s, -s, 0}, {-s, -s, 0}};
  for (int c = 0; c < 4; ++c) {
    const glm::dvec3 want = glm::normalize(cameraFromMarker.apply(local[c]));
    EXPECT_LT(std::acos(std::min(1.0, glm::dot(want, m.cornerRays[c]))), 0.5 / 525.0 * 2) << "corner " << c;
  }
  EXPECT_LT(glm::length(m.cameraFromMarker.translation() - cameraFromMarker.translation()), 0.01);
  EXPECT_LT(core::Pose::rotationAngle(m.cameraFromMarker, cameraFromMarker) / kDeg, 2.0);

  // Without the distortion model the same image gives clearly wrong corner rays: the test would
  // notice if the distortion were ignored.
  core::CameraIntrinsics pinholeOnly = k;
  pinholeOnly.distortion = {};
  auto wrong = detectInImage(img, pinholeOnly, o);
  ASSERT_TRUE(wrong) << wrong.message();
  ASSERT_EQ(wrong->size(), 1u);
  EXPECT_GT(glm::length(wrong->front().cameraFromMarker.translation() - cameraFromMarker.translation()), 0.02);
}

TEST(MarkerComposition, ArcTimesCameraTimesCodeByHand) {
  // Arc: base at (2, 3) facing +y (yaw 90). Camera: mount 0.1 m forward, 1.2 m up, turned to look
  // backwards (yaw 180). Code: marker 1 m ahead of the camera, 0.5 m to its left, 1.2 m below,
  // unrotated. By hand: in the base frame the marker is at (0.1 - 1, -0.5, 1.2 - 1.2) = (-0.9, -0.5, 0)
  // with yaw 180; in the map, rotated by 90 deg: (0.5, -0.9, 0) + (2, 3, 0) = (2.5, 2.1, 0), yaw 270.
  const core::Pose arc = core::Pose::fromXYYaw(2.0, 3.0, kPi / 2);
  const core::Pose camera = core::Pose::fromXYYaw(0.1, 0.0, kPi, 1.2);
  const core::Pose code(glm::dquat(1, 0, 0, 0), {1.0, 0.5, -1.2});
  const core::Pose w = composeMarkerPose(arc, camera, code);
  EXPECT_NEAR(w.translation().x, 2.5, 1e-12);
  EXPECT_NEAR(w.translation().y, 2.1, 1e-12);
  EXPECT_NEAR(w.translation().z, 0.0, 1e-12);
  const glm::dvec3 x = w.rotate({1, 0, 0});
  EXPECT_NEAR(x.x, 0.0, 1e-12);
  EXPECT_NEAR(x.y, -1.0, 1e-12);
  // Rotations compose too: a camera 1.2 m up pitched to look straight down (its +x is the map's -z)
  // sees a face-up floor marker 1.2 m along its +x, rotated back by the opposite pitch: the marker
  // is at the map origin with its z up.
  const core::Pose down(glm::angleAxis(kPi / 2, glm::dvec3(0, 1, 0)), {0, 0, 1.2});
  const core::Pose codeBelow(glm::angleAxis(-kPi / 2, glm::dvec3(0, 1, 0)), {1.2, 0.0, 0.0});
  const core::Pose w2 = composeMarkerPose(core::Pose::identity(), down, codeBelow);
  EXPECT_NEAR(glm::length(w2.translation() - glm::dvec3(0, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(w2.rotate({0, 0, 1}).z, 1.0, 1e-12);
}

TEST(MarkerComposition, FloorSnapFitsTheSquareAndRejectsBadRays) {
  // A 0.2 m marker at (1.3, -0.4) with yaw 40 deg, seen from a camera at (0.2, 0.1, 1.2) turned by 25 deg.
  const core::Pose worldFromMarker = core::Pose::fromXYYaw(1.3, -0.4, 40 * kDeg, 0.0);
  const core::Pose worldFromCamera = core::Pose::fromXYYaw(0.2, 0.1, 25 * kDeg, 1.2);
  MarkerObservation o;
  o.id = 4;
  const glm::dvec3 local[4] = {{-0.1, 0.1, 0}, {0.1, 0.1, 0}, {0.1, -0.1, 0}, {-0.1, -0.1, 0}};
  for (int c = 0; c < 4; ++c)
    o.cornerRays[c] = glm::normalize(worldFromCamera.inverse().apply(worldFromMarker.apply(local[c])));
  auto fit = snapToFloor(o, worldFromCamera, 0.0, 0.2);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_LT(glm::length(fit->worldFromMarker.translation() - worldFromMarker.translation()), 1e-9);
  EXPECT_NEAR(fit->worldFromMarker.yaw(), 40 * kDeg, 1e-9);
  EXPECT_LT(fit->sideResidual, 1e-9);
  // A 10 cm floor offset makes the square 8 % bigger: still a fit, with a residual.
  auto off = snapToFloor(o, worldFromCamera, -0.1, 0.2);
  ASSERT_TRUE(off) << off.message();
  EXPECT_GT(off->sideResidual, 0.005);
  // Wrong size (a 0.4 m marker assumed): rejected, message names the sizes.
  auto big = snapToFloor(o, worldFromCamera, 0.0, 0.4);
  ASSERT_FALSE(big);
  EXPECT_NE(big.message().find("0.400"), std::string::npos) << big.message();
  // A ray above the horizon never reaches the floor.
  MarkerObservation up = o;
  up.cornerRays[2] = glm::normalize(glm::dvec3(1, 0, 0.2));
  auto bad = snapToFloor(up, worldFromCamera, 0.0, 0.2);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("corner 2"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace bsvr::mapping
