#include "bsvr/mapping/markers/MarkerDetector.h"

#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <utility>

#include "bsvr/core/Equirectangular.h"

namespace bsvr::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

const std::vector<std::pair<std::string, int>>& dictionaryTable() {
  static const std::vector<std::pair<std::string, int>> table = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
      {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
  };
  return table;
}

core::Result<cv::Ptr<cv::aruco::Dictionary>> dictionaryFor(const std::string& where, const std::string& name) {
  for (const auto& [n, id] : dictionaryTable())
    if (n == name) return cv::aruco::getPredefinedDictionary(id);
  std::string known;
  for (const auto& [n, id] : dictionaryTable()) known += (known.empty() ? "" : ", ") + n;
  return core::fail("{}: unknown ArUco dictionary '{}' (known: {})", where, name, known);
}

core::Status checkOptions(const std::string& where, const MarkerDetectorOptions& o) {
  if (!(o.markerSize > 0) || !std::isfinite(o.markerSize))
    return core::fail("{}: options: marker size {} m must be positive", where, o.markerSize);
  if (!(o.viewFovDeg > 10 && o.viewFovDeg < 170))
    return core::fail("{}: options: view field of view {} deg must be in (10, 170)", where, o.viewFovDeg);
  if (!(o.yawStepDeg > 0 && o.yawStepDeg < o.viewFovDeg) || !(o.pitchStepDeg > 0 && o.pitchStepDeg < o.viewFovDeg))
    return core::fail("{}: options: yaw/pitch steps {} / {} deg must be positive and below the field of view {} deg (views must overlap)",
                      where, o.yawStepDeg, o.pitchStepDeg, o.viewFovDeg);
  if (!(o.resolutionScale > 0.2 && o.resolutionScale <= 4))
    return core::fail("{}: options: resolution scale {} must be in (0.2, 4]", where, o.resolutionScale);
  return {};
}

cv::Ptr<cv::aruco::DetectorParameters> detectorParameters(const MarkerDetectorOptions& o) {
  cv::Ptr<cv::aruco::DetectorParameters> p = cv::aruco::DetectorParameters::create();
  p->cornerRefinementMethod = o.cornerRefinement ? cv::aruco::CORNER_REFINE_SUBPIX : cv::aruco::CORNER_REFINE_NONE;
  p->cornerRefinementWinSize = 4;
  p->cornerRefinementMaxIterations = 50;
  p->cornerRefinementMinAccuracy = 0.01;
  return p;
}

cv::Mat toGrey(const core::ImageU8& img) {
  cv::Mat src(img.height, img.width, CV_8UC(img.channels), const_cast<std::uint8_t*>(img.data.data()));
  cv::Mat grey;
  if (img.channels == 1)
    grey = src.clone();
  else if (img.channels == 3)
    cv::cvtColor(src, grey, cv::COLOR_RGB2GRAY);
  else
    cv::cvtColor(src, grey, cv::COLOR_RGBA2GRAY);
  return grey;
}

core::Status checkImage(const std::string& where, const core::ImageU8& img) {
  if (img.empty() || img.width <= 0 || img.height <= 0) return core::fail("{}: the image is empty", where);
  if (img.channels != 1 && img.channels != 3 && img.channels != 4)
    return core::fail("{}: {} channels (grey, RGB or RGBA expected)", where, img.channels);
  if (img.data.size() != img.pixelCount() * static_cast<std::size_t>(img.channels))
    return core::fail("{}: {} bytes for {}x{}x{}", where, img.data.size(), img.width, img.height, img.channels);
  return {};
}

// The marker's corners in its own frame, in OpenCV's order (IPPE_SQUARE requires exactly this).
std::vector<cv::Point3d> squareObjectPoints(double s) {
  return {{-s / 2, s / 2, 0}, {s / 2, s / 2, 0}, {s / 2, -s / 2, 0}, {-s / 2, -s / 2, 0}};
}

glm::dmat3 toGlm(const cv::Matx33d& m) {
  glm::dmat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r[j][i] = m(i, j);  // glm is column-major
  return r;
}

// Pose of the marker in the camera (pinhole) frame from its four image corners; the reprojection
// error (RMS, pixels) is returned through `rms`.
core::Pose solveSquare(const std::vector<cv::Point2f>& corners, const cv::Matx33d& K, const cv::Mat& dist, double size,
                       double& rms) {
  std::vector<cv::Point2d> img(corners.begin(), corners.end());
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat errs;
  cv::solvePnPGeneric(squareObjectPoints(size), img, K, dist, rvecs, tvecs, false, cv::SOLVEPNP_IPPE_SQUARE,
                      cv::noArray(), cv::noArray(), errs);
  if (rvecs.empty()) {
    rms = 1e9;
    return {};
  }
  // solvePnPGeneric sorts by reprojection error: the first one is the better of IPPE's two.
  cv::Matx33d R;
  cv::Rodrigues(rvecs[0], R);
  const cv::Vec3d t(tvecs[0].reshape(1, 3));
  rms = errs.empty() ? 0.0 : errs.at<double>(0);
  return core::Pose(glm::quat_cast(toGlm(R)), glm::dvec3(t[0], t[1], t[2]));
}

// One perspective view of the panorama: the optical frame's rotation in the panorama frame and the
// remap tables (panorama pixel-index coordinates of every view pixel, on the padded panorama).
struct View {
  glm::dmat3 panoFromView{1.0};
  cv::Mat mapX, mapY;
};
struct ViewSet {
  int size = 0;
  double focal = 0.0, centre = 0.0;
  std::vector<View> views;
};
constexpr int kPad = 4;  // wrapped columns / replicated rows around the panorama for the seam and poles

std::shared_ptr<const ViewSet> viewSetFor(int width, int height, const MarkerDetectorOptions& o) {
  using Key = std::tuple<int, int, double, double, double, double>;
  static std::mutex mutex;
  static std::map<Key, std::shared_ptr<const ViewSet>> cache;
  const Key key{width, height, o.viewFovDeg, o.yawStepDeg, o.pitchStepDeg, o.resolutionScale};
  std::lock_guard lock(mutex);
  if (auto it = cache.find(key); it != cache.end()) return it->second;

  auto set = std::make_shared<ViewSet>();
  // Angular resolution at the view centre matched to the panorama's (2 pi / width per pixel).
  set->focal = o.resolutionScale * width / (2.0 * std::numbers::pi);
  set->size = static_cast<int>(std::ceil(2.0 * set->focal * std::tan(o.viewFovDeg * kDeg / 2)));
  set->centre = (set->size - 1) / 2.0;
  std::vector<std::pair<double, double>> yawPitch;
  const int pitchRows = static_cast<int>(std::ceil(90.0 / o.pitchStepDeg - 1e-9));
  for (int r = -pitchRows; r <= pitchRows; ++r) {
    const double pitch = std::clamp(r * o.pitchStepDeg, -90.0, 90.0);
    if (std::abs(pitch) > 90.0 - 1e-9) {
      yawPitch.emplace_back(0.0, pitch);  // a pole: one view covers every azimuth
      continue;
    }
    // Steps along the row shrink with cos(pitch) in angle on the sphere; keep the same count (simpler, more overlap).
    const int n = static_cast<int>(std::ceil(360.0 / o.yawStepDeg - 1e-9));
    for (int k = 0; k < n; ++k) yawPitch.emplace_back(k * 360.0 / n + (r % 2 != 0 ? 180.0 / n : 0.0), pitch);
  }
  for (const auto& [yawDeg, pitchDeg] : yawPitch) {
    const double yaw = yawDeg * kDeg, pitch = pitchDeg * kDeg;
    const glm::dvec3 fwd(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    const glm::dvec3 right(std::sin(yaw), -std::cos(yaw), 0.0);
    const glm::dvec3 down = glm::cross(fwd, right);
    View v;
    v.panoFromView = glm::dmat3(right, down, fwd);
    v.mapX.create(set->size, set->size, CV_32F);
    v.mapY.create(set->size, set->size, CV_32F);
    for (int y = 0; y < set->size; ++y) {
      auto* mx = v.mapX.ptr<float>(y);
      auto* my = v.mapY.ptr<float>(y);
      for (int x = 0; x < set->size; ++x) {
        const glm::dvec3 ray = v.panoFromView * glm::dvec3((x - set->centre) / set->focal, (y - set->centre) / set->focal, 1.0);
        const glm::dvec2 uv = core::equirectPixel(ray, width, height);
        mx[x] = static_cast<float>(uv.x - 0.5 + kPad);
        my[x] = static_cast<float>(uv.y - 0.5 + kPad);
      }
    }
    set->views.push_back(std::move(v));
  }
  cache.emplace(key, set);
  return set;
}

double angleBetween(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

}  // namespace

const std::vector<std::string>& markerDictionaryNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, id] : dictionaryTable()) n.push_back(name);
    return n;
  }();
  return names;
}

core::Result<std::vector<MarkerObservation>> detectInPanorama(const core::ImageU8& equirect, const MarkerDetectorOptions& options) {
  const std::string where = "mapping::detectInPanorama()";
  if (core::Status s = checkImage(where, equirect); !s) return s.error();
  if (equirect.width != 2 * equirect.height)
    return core::fail("{}: {}x{} is not an equirectangular panorama (width must be twice the height)", where, equirect.width,
                      equirect.height);
  if (core::Status s = checkOptions(where, options); !s) return s.error();
  auto dict = dictionaryFor(where, options.dictionary);
  if (!dict) return dict.error();

  try {
    const cv::Mat grey = toGrey(equirect);
    cv::Mat padded, tmp;
    cv::copyMakeBorder(grey, tmp, 0, 0, kPad, kPad, cv::BORDER_WRAP);
    cv::copyMakeBorder(tmp, padded, kPad, kPad, 0, 0, cv::BORDER_REPLICATE);
    const std::shared_ptr<const ViewSet> set = viewSetFor(equirect.width, equirect.height, options);
    const cv::Matx33d K(set->focal, 0, set->centre, 0, set->focal, set->centre, 0, 0, 1);
    const cv::Ptr<cv::aruco::DetectorParameters> params = detectorParameters(options);
    const double margin = 3.0;  // pixels: a corner this close to the view border may be cut

    std::map<int, MarkerObservation> best;
    cv::Mat view;
    for (const View& v : set->views) {
      cv::remap(padded, view, v.mapX, v.mapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
      std::vector<std::vector<cv::Point2f>> corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(view, *dict, corners, ids, params);
      for (std::size_t i = 0; i < ids.size(); ++i) {
        const auto& c = corners[i];
        bool inside = true;
        for (const cv::Point2f& p : c)
          inside &= p.x >= margin && p.y >= margin && p.x <= set->size - 1 - margin && p.y <= set->size - 1 - margin;
        if (!inside) continue;
        MarkerObservation o;
        o.id = ids[i];
        glm::dvec3 centreRay(0.0);
        double side = 0.0;
        for (int k = 0; k < 4; ++k) {
          const glm::dvec3 local((c[k].x - set->centre) / set->focal, (c[k].y - set->centre) / set->focal, 1.0);
          o.cornerRays[k] = glm::normalize(v.panoFromView * local);
          o.corners[k] = core::equirectPixel(o.cornerRays[k], equirect.width, equirect.height);
          centreRay += o.cornerRays[k];
          side += std::hypot(c[k].x - c[(k + 1) % 4].x, c[k].y - c[(k + 1) % 4].y) / 4;
        }
        o.offAxisDeg = angleBetween(centreRay, v.panoFromView[2]) / kDeg;
        auto it = best.find(o.id);
        if (it != best.end() && it->second.offAxisDeg <= o.offAxisDeg) continue;
        double rms = 0.0;
        const core::Pose viewFromMarker = solveSquare(c, K, cv::Mat(), options.markerSize, rms);
        if (rms > 1e8) continue;
        o.cameraFromMarker = core::Pose(glm::quat_cast(v.panoFromView), glm::dvec3(0.0)) * viewFromMarker;
        o.distance = glm::length(o.cameraFromMarker.translation());
        o.sidePixels = side;
        o.reprojectionErrorPx = rms;
        best[o.id] = o;
      }
    }
    std::vector<MarkerObservation> out;
    for (auto& [id, o] : best) out.push_back(o);
    return out;
  } catch (const cv::Exception& e) {
    return core::fail("{}: OpenCV: {}", where, e.what());
  }
}

core::Result<std::vector<MarkerObservation>> detectInImage(const core::ImageU8& image, const core::CameraIntrinsics& k,
                                                          const MarkerDetectorOptions& options) {
  const std::string where = "mapping::detectInImage()";
  if (core::Status s = checkImage(where, image); !s) return s.error();
  if (image.width != k.width || image.height != k.height)
    return core::fail("{}: image {}x{} disagrees with the intrinsics' {}x{}", where, image.width, image.height, k.width, k.height);
  if (!(k.fx > 0) || !(k.fy > 0)) return core::fail("{}: intrinsics: focal lengths {} / {} must be positive", where, k.fx, k.fy);
  if (core::Status s = checkOptions(where, options); !s) return s.error();
  auto dict = dictionaryFor(where, options.dictionary);
  if (!dict) return dict.error();
  try {
    const cv::Mat grey = toGrey(image);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(grey, *dict, corners, ids, detectorParameters(options));
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::array<double, 8> d = k.distortion.toOpenCvOrder();
    const cv::Mat dist = cv::Mat(1, 8, CV_64F, const_cast<double*>(d.data())).clone();
    std::map<int, MarkerObservation> best;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      MarkerObservation o;
      o.id = ids[i];
      glm::dvec3 centreRay(0.0);
      double side = 0.0;
      for (int c = 0; c < 4; ++c) {
        const glm::dvec2 px(corners[i][c].x, corners[i][c].y);
        const glm::dvec2 n = k.undistortNormalized({(px.x - k.cx) / k.fx, (px.y - k.cy) / k.fy});
        o.corners[c] = px;
        o.cornerRays[c] = glm::normalize(glm::dvec3(n, 1.0));
        centreRay += o.cornerRays[c];
        side += std::hypot(corners[i][c].x - corners[i][(c + 1) % 4].x, corners[i][c].y - corners[i][(c + 1) % 4].y) / 4;
      }
      o.offAxisDeg = angleBetween(centreRay, {0, 0, 1}) / kDeg;
      double rms = 0.0;
      o.cameraFromMarker = solveSquare(corners[i], K, dist, options.markerSize, rms);
      if (rms > 1e8) continue;
      o.distance = glm::length(o.cameraFromMarker.translation());
      o.sidePixels = side;
      o.reprojectionErrorPx = rms;
      // The same id twice in one image is a false detection of one of them: keep the larger.
      auto it = best.find(o.id);
      if (it != best.end() && it->second.sidePixels >= o.sidePixels) continue;
      best[o.id] = o;
    }
    std::vector<MarkerObservation> out;
    for (auto& [id, o] : best) out.push_back(o);
    return out;
  } catch (const cv::Exception& e) {
    return core::fail("{}: OpenCV: {}", where, e.what());
  }
}

core::Pose composeMarkerPose(const core::Pose& worldFromBase, const core::Pose& baseFromCamera, const core::Pose& cameraFromMarker) {
  return worldFromBase * baseFromCamera * cameraFromMarker;
}

core::Result<FloorFit> snapToFloor(const MarkerObservation& o, const core::Pose& worldFromCamera, double floorZ, double markerSize) {
  const std::string where = "mapping::snapToFloor()";
  const glm::dvec3 origin = worldFromCamera.translation();
  std::array<glm::dvec3, 4> p{};
  for (int k = 0; k < 4; ++k) {
    const glm::dvec3 d = worldFromCamera.rotate(o.cornerRays[k]);
    if (std::abs(d.z) < 1e-9) return core::fail("{}: marker {}: corner {} ray is parallel to the floor", where, o.id, k);
    const double t = (floorZ - origin.z) / d.z;
    if (!(t > 0)) return core::fail("{}: marker {}: corner {} ray does not reach the floor in front of the camera", where, o.id, k);
    p[k] = origin + t * d;
  }
  // Corners: 0 top-left, 1 top-right, 2 bottom-right, 3 bottom-left of the printed image.
  const glm::dvec3 xDir = (p[1] - p[0]) + (p[2] - p[3]);
  const glm::dvec3 yDir = (p[0] - p[3]) + (p[1] - p[2]);
  if (glm::cross(xDir, yDir).z <= 0) return core::fail("{}: marker {}: seen from below the floor (mirrored)", where, o.id);
  const glm::dvec2 xh = glm::normalize(glm::dvec2(xDir)), yh = glm::normalize(glm::dvec2(yDir));
  const glm::dvec2 h = xh + glm::dvec2(yh.y, -yh.x);  // y rotated by -90 degrees points along x
  const double yaw = std::atan2(h.y, h.x);
  double side = 0.0;
  for (int k = 0; k < 4; ++k) side += glm::length(p[(k + 1) % 4] - p[k]) / 4;
  if (std::abs(side - markerSize) > 0.25 * markerSize)
    return core::fail("{}: marker {}: fitted side {:.3f} m is not the marker size {:.3f} m (not on the floor?)", where, o.id, side,
                      markerSize);
  const glm::dvec3 centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
  FloorFit fit;
  fit.worldFromMarker = core::Pose::fromXYYaw(centre.x, centre.y, yaw, floorZ);
  const double s = markerSize / 2;
  const glm::dvec3 local[4] = {{-s, s, 0}, {s, s, 0}, {s, -s, 0}, {-s, -s, 0}};
  double sq = 0.0;
  for (int k = 0; k < 4; ++k) {
    const glm::dvec3 e = fit.worldFromMarker.apply(local[k]) - p[k];
    sq += glm::dot(e, e);
  }
  fit.sideResidual = std::sqrt(sq / 4);
  return fit;
}

}  // namespace bsvr::mapping
