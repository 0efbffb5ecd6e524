#include "bsvr/mapping/rgbd/Recording.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <fstream>
#include <sstream>

#include "bsvr/io/Image.h"
#include "bsvr/io/Tum.h"

namespace bsvr::mapping {
namespace fs = std::filesystem;

namespace {

bool parseNumber(std::string_view s, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string_view> splitWs(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// ------------------------------------------------------------------------------- calibration.json
// The reader is strict: a calibration that is half-read would put the camera somewhere plausible but
// wrong, which is much harder to notice than an error naming the field.
struct JsonReader {
  std::string file;
  std::string_view fn;

  core::Result<const nlohmann::json*> child(const nlohmann::json& j, const std::string& where,
                                            const char* key) const {
    if (!j.is_object()) return core::fail("{}: {}: {} is not an object", fn, file, where);
    auto it = j.find(key);
    if (it == j.end()) return core::fail("{}: {}: {}.{} is missing", fn, file, where, key);
    return &*it;
  }
  core::Result<double> number(const nlohmann::json& j, const std::string& where, const char* key) const {
    auto c = child(j, where, key);
    if (!c) return c.error();
    if (!(*c)->is_number()) return core::fail("{}: {}: {}.{} is not a number", fn, file, where, key);
    const double v = (*c)->get<double>();
    if (!std::isfinite(v)) return core::fail("{}: {}: {}.{} is not finite", fn, file, where, key);
    return v;
  }
  core::Result<std::vector<double>> numbers(const nlohmann::json& j, const std::string& where, const char* key,
                                            std::size_t n) const {
    auto c = child(j, where, key);
    if (!c) return c.error();
    const nlohmann::json& a = **c;
    if (!a.is_array() || a.size() != n)
      return core::fail("{}: {}: {}.{} must be an array of {} numbers", fn, file, where, key, n);
    std::vector<double> out;
    for (std::size_t i = 0; i < n; ++i) {
      if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
        return core::fail("{}: {}: {}.{}[{}] is not a finite number", fn, file, where, key, i);
      out.push_back(a[i].get<double>());
    }
    return out;
  }
  core::Result<core::Pose> pose(const nlohmann::json& j, const std::string& where) const {
    auto m = child(j, where, "mount");
    if (!m) return m.error();
    const std::string w = where + ".mount";
    auto t = numbers(**m, w, "translation", 3);
    if (!t) return t.error();
    auto q = numbers(**m, w, "rotation_xyzw", 4);
    if (!q) return q.error();
    const glm::dquat r((*q)[3], (*q)[0], (*q)[1], (*q)[2]);
    const double len = glm::length(r);
    if (!(std::abs(len - 1.0) < 1e-3))
      return core::fail("{}: {}: {}.rotation_xyzw has length {}, expected a unit quaternion", fn, file, w, len);
    return core::Pose(r / len, glm::dvec3((*t)[0], (*t)[1], (*t)[2]));
  }
};

// ------------------------------------------------------------------------------ panoramas.txt
core::Result<std::vector<RecordingPanorama>> readPanoramas(const fs::path& dir) {
  constexpr std::string_view fn = "mapping::openRecording()";
  const fs::path path = dir / "panoramas.txt";
  std::ifstream in(path);
  if (!in) return core::fail("{}: {}: cannot open", fn, path.string());
  std::vector<RecordingPanorama> out;
  std::string raw;
  int lineNo = 0;
  while (std::getline(in, raw)) {
    ++lineNo;
    const std::string_view line = trim(raw);
    if (line.empty() || line[0] == '#') continue;
    const auto tok = splitWs(line);
    if (tok.size() != 9)
      return core::fail("{}: {}: line {}: expected 9 values 't file tx ty tz qx qy qz qw', got {}", fn,
                        path.string(), lineNo, tok.size());
    double v[9];
    for (int i = 0; i < 9; ++i) {
      if (i == 1) continue;
      if (!parseNumber(tok[i], v[i]))
        return core::fail("{}: {}: line {}: value {} '{}' is not a number", fn, path.string(), lineNo, i + 1, tok[i]);
    }
    const glm::dquat q(v[8], v[5], v[6], v[7]);
    const double len = glm::length(q);
    if (!(len > 1e-9)) return core::fail("{}: {}: line {}: quaternion has zero length", fn, path.string(), lineNo);
    out.push_back({v[0], dir / std::string(tok[1]), core::Pose(q / len, glm::dvec3(v[2], v[3], v[4]))});
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.timestamp < b.timestamp; });
  return out;
}

// Keeps entries with strictly increasing timestamps; the rest are dropped with a warning, since
// associate() would otherwise pair frames whose order disagrees with the recording's time.
template <class T>
std::vector<T> dropOutOfOrder(std::vector<T> list, const std::string& file, std::vector<std::string>& warnings) {
  std::vector<T> kept;
  kept.reserve(list.size());
  std::size_t dropped = 0;
  std::string first;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (!kept.empty() && !(list[i].timestamp > kept.back().timestamp)) {
      if (dropped++ == 0)
        first = fmt::format("entry {} (t = {:.6f} after {:.6f})", i + 1, list[i].timestamp, kept.back().timestamp);
      continue;
    }
    kept.push_back(std::move(list[i]));
  }
  if (dropped > 0)
    warnings.push_back(fmt::format("{}: {} entr{} with a timestamp not after the previous one dropped, first {}", file,
                                   dropped, dropped == 1 ? "y" : "ies", first));
  return kept;
}

}  // namespace

// -------------------------------------------------------------------------------- intrinsics
std::optional<core::CameraIntrinsics> tumIntrinsicsForName(const std::string& name) {
  // https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats: "Intrinsic Camera Calibration".
  // fr1/fr2 depth images are registered to the colour camera, so the colour calibration applies to both.
  core::CameraIntrinsics k;
  if (name.find("freiburg1") != std::string::npos) {
    k = core::CameraIntrinsics::pinhole(640, 480, 517.3, 516.5, 318.6, 255.3);
    k.distortion.k1 = 0.2624;
    k.distortion.k2 = -0.9531;
    k.distortion.p1 = -0.0054;
    k.distortion.p2 = 0.0026;
    k.distortion.k3 = 1.1633;
  } else if (name.find("freiburg2") != std::string::npos) {
    k = core::CameraIntrinsics::pinhole(640, 480, 520.9, 521.0, 325.1, 249.7);
    k.distortion.k1 = 0.2312;
    k.distortion.k2 = -0.7849;
    k.distortion.p1 = -0.0033;
    k.distortion.p2 = -0.0001;
    k.distortion.k3 = 0.9172;
  } else if (name.find("freiburg3") != std::string::npos) {
    // fr3 images were recorded undistorted (the benchmark lists zero distortion for them).
    k = core::CameraIntrinsics::pinhole(640, 480, 535.4, 539.2, 320.1, 247.6);
  } else {
    return std::nullopt;
  }
  return k;
}

core::Result<core::CameraIntrinsics> parseIntrinsics(const std::string& text, int width, int height) {
  constexpr std::string_view fn = "mapping::parseIntrinsics()";
  static const char* names[] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view field = trim(std::string_view(text).substr(pos, end - pos));
    if (v.size() >= 9)
      return core::fail("{}: '{}': more than 9 values; expected fx,fy,cx,cy[,k1,k2,p1,p2,k3]", fn, text);
    double x = 0;
    if (!parseNumber(field, x))
      return core::fail("{}: '{}': {} '{}' is not a number; expected fx,fy,cx,cy[,k1,k2,p1,p2,k3]", fn, text,
                        names[v.size()], field);
    v.push_back(x);
    pos = end + 1;
  }
  if (v.size() != 4 && v.size() != 9)
    return core::fail("{}: '{}': {} values; expected 4 (fx,fy,cx,cy) or 9 (with k1,k2,p1,p2,k3)", fn, text, v.size());
  if (!(v[0] > 0) || !(v[1] > 0)) return core::fail("{}: '{}': fx and fy must be positive", fn, text);
  if (width < 0 || height < 0 || (width == 0) != (height == 0))
    return core::fail("{}: image size {}x{} is not valid", fn, width, height);
  core::CameraIntrinsics k = core::CameraIntrinsics::pinhole(width, height, v[0], v[1], v[2], v[3]);
  if (v.size() == 9) {
    k.distortion.k1 = v[4];
    k.distortion.k2 = v[5];
    k.distortion.p1 = v[6];
    k.distortion.p2 = v[7];
    k.distortion.k3 = v[8];
  }
  return k;
}

core::Result<core::PlatformCalibration> readCalibrationJson(const fs::path& path) {
  constexpr std::string_view fn = "mapping::readCalibrationJson()";
  std::ifstream in(path);
  if (!in) return core::fail("{}: {}: cannot open", fn, path.string());
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    return core::fail("{}: {}: not valid JSON: {}", fn, path.string(), e.what());
  }
  const JsonReader r{path.string(), fn};
  if (!j.is_object()) return core::fail("{}: {}: top level is not an object", fn, path.string());
  if (auto it = j.find("version"); it != j.end() && !(it->is_number_integer() && it->get<int>() == 1))
    return core::fail("{}: {}: version {} is not supported (expected 1)", fn, path.string(), it->dump());

  core::PlatformCalibration c;
  auto rgbd = r.child(j, "calibration", "rgbd");
  if (!rgbd) return rgbd.error();
  auto kj = r.child(**rgbd, "rgbd", "intrinsics");
  if (!kj) return kj.error();
  {
    const std::string w = "rgbd.intrinsics";
    double v[6];
    const char* keys[] = {"width", "height", "fx", "fy", "cx", "cy"};
    for (int i = 0; i < 6; ++i) {
      auto x = r.number(**kj, w, keys[i]);
      if (!x) return x.error();
      v[i] = *x;
    }
    if (!(v[0] >= 1 && v[1] >= 1 && v[0] == std::floor(v[0]) && v[1] == std::floor(v[1])))
      return core::fail("{}: {}: {}.width/height must be positive integers", fn, path.string(), w);
    if (!(v[2] > 0 && v[3] > 0)) return core::fail("{}: {}: {}.fx/fy must be positive", fn, path.string(), w);
    c.rgbd = core::CameraIntrinsics::pinhole(static_cast<int>(v[0]), static_cast<int>(v[1]), v[2], v[3], v[4], v[5]);
    auto d = r.numbers(**kj, w, "distortion_opencv", 8);
    if (!d) return d.error();
    c.rgbd.distortion = {(*d)[0], (*d)[1], (*d)[2], (*d)[3], (*d)[4], (*d)[5], (*d)[6], (*d)[7]};
  }
  auto mount = r.pose(**rgbd, "rgbd");
  if (!mount) return mount.error();
  c.rgbdMount = *mount;
  auto units = r.number(**rgbd, "rgbd", "depth_units_per_metre");
  if (!units) return units.error();
  if (!(*units > 0)) return core::fail("{}: {}: rgbd.depth_units_per_metre must be positive", fn, path.string());
  c.depthUnitsPerMetre = *units;

  if (auto tj = (*rgbd)->find("tilt_unit"); tj != (*rgbd)->end()) {
    const std::string w = "rgbd.tilt_unit";
    double v[4];
    const char* keys[] = {"min_rad", "max_rad", "rate_radps", "encoder_step_rad"};
    for (int i = 0; i < 4; ++i) {
      auto x = r.number(*tj, w, keys[i]);
      if (!x) return x.error();
      v[i] = *x;
    }
    if (!(v[0] <= v[1] && v[2] >= 0 && v[3] >= 0))
      return core::fail("{}: {}: {} needs min_rad <= max_rad and a non-negative rate and encoder step", fn,
                        path.string(), w);
    c.rgbdTilt = {true, v[0], v[1], v[2], v[3]};
  }

  auto pano = r.child(j, "calibration", "panorama");
  if (!pano) return pano.error();
  auto pmount = r.pose(**pano, "panorama");
  if (!pmount) return pmount.error();
  c.panoramaMount = *pmount;

  auto lasers = r.child(j, "calibration", "lasers");
  if (!lasers) return lasers.error();
  if (!(*lasers)->is_array()) return core::fail("{}: {}: lasers is not an array", fn, path.string());
  for (std::size_t i = 0; i < (*lasers)->size(); ++i) {
    const nlohmann::json& lj = (**lasers)[i];
    const std::string w = fmt::format("lasers[{}]", i);
    core::LaserScan l;
    auto sensor = r.child(lj, w, "sensor");
    if (!sensor) return sensor.error();
    if (!(*sensor)->is_string()) return core::fail("{}: {}: {}.sensor is not a string", fn, path.string(), w);
    l.sensor = (*sensor)->get<std::string>();
    auto lm = r.pose(lj, w);
    if (!lm) return lm.error();
    l.mount = *lm;
    double v[4];
    const char* keys[] = {"angle_min", "angle_increment", "range_min", "range_max"};
    for (int k = 0; k < 4; ++k) {
      auto x = r.number(lj, w, keys[k]);
      if (!x) return x.error();
      v[k] = *x;
    }
    l.angleMin = v[0];
    l.angleIncrement = v[1];
    l.rangeMin = v[2];
    l.rangeMax = v[3];
    // "beams" is informational (the writer stores ranges.size(), 0 for geometry-only calibrations);
    // PlatformCalibration keeps `ranges` empty, so it is only checked for sanity.
    if (auto b = lj.find("beams"); b != lj.end() && !(b->is_number_unsigned() || (b->is_number_integer() && b->get<long long>() >= 0)))
      return core::fail("{}: {}: {}.beams is not a non-negative integer", fn, path.string(), w);
    c.lasers.push_back(std::move(l));
  }

  auto limits = r.child(j, "calibration", "limits");
  if (!limits) return limits.error();
  auto speed = r.number(**limits, "limits", "max_speed_mps");
  if (!speed) return speed.error();
  auto turn = r.number(**limits, "limits", "max_turn_rate_radps");
  if (!turn) return turn.error();
  c.maxSpeed = *speed;
  c.maxTurnRate = *turn;
  return c;
}

// -------------------------------------------------------------------------------- openRecording
core::Result<RgbdRecording> openRecording(const fs::path& dir, const RecordingOptions& options) {
  constexpr std::string_view fn = "mapping::openRecording()";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return core::fail("{}: {}: not a folder", fn, dir.string());
  for (const char* name : {"rgb.txt", "depth.txt"})
    if (!fs::exists(dir / name, ec))
      return core::fail("{}: {}: no {}; not a TUM-layout recording (rgb.txt, depth.txt)", fn, dir.string(), name);

  RgbdRecording rec;
  rec.dir = dir;
  auto rgbList = io::readTumList(dir / "rgb.txt");
  if (!rgbList) return rgbList.error();
  auto depthList = io::readTumList(dir / "depth.txt");
  if (!depthList) return depthList.error();
  const auto rgb = dropOutOfOrder(std::move(rgbList).value(), "rgb.txt", rec.warnings);
  const auto depth = dropOutOfOrder(std::move(depthList).value(), "depth.txt", rec.warnings);
  if (rgb.empty()) return core::fail("{}: {}: rgb.txt lists no images", fn, (dir / "rgb.txt").string());
  if (depth.empty()) return core::fail("{}: {}: depth.txt lists no images", fn, (dir / "depth.txt").string());

  std::vector<double> tr, td;
  for (const auto& e : rgb) tr.push_back(e.timestamp);
  for (const auto& e : depth) td.push_back(e.timestamp);
  const auto pairs = io::associate(tr, td, options.maxAssociationDifference);
  if (pairs.empty())
    return core::fail("{}: {}: no rgb/depth pair within {} s of each other", fn, dir.string(),
                      options.maxAssociationDifference);
  if (pairs.size() < rgb.size())
    rec.warnings.push_back(fmt::format("rgb.txt: {} of {} images have no depth image within {} s and were dropped",
                                       rgb.size() - pairs.size(), rgb.size(), options.maxAssociationDifference));
  for (const auto& [i, j] : pairs) {
    RecordingFrame f;
    f.index = rec.frames.size();
    f.timestamp = tr[i];
    f.rgb = dir / rgb[i].value;
    f.depth = dir / depth[j].value;
    rec.frames.push_back(std::move(f));
  }
  std::vector<double> frameTimes;
  for (const auto& f : rec.frames) frameTimes.push_back(f.timestamp);

  // Poses per frame: odometry.txt has one line per RGB frame at the same timestamp; groundtruth.txt
  // (mocap at 100 Hz for TUM) is matched as the benchmark's tools do, nearest within the window.
  const auto attach = [&](const char* name, bool& has, auto member) -> core::Status {
    const fs::path p = dir / name;
    if (!fs::exists(p, ec)) return {};
    auto traj = io::readTumTrajectory(p);
    if (!traj) return traj.error();
    auto poses = dropOutOfOrder(std::move(traj).value(), name, rec.warnings);
    std::vector<double> tp;
    for (const auto& e : poses) tp.push_back(e.timestamp);
    const auto m = io::associate(frameTimes, tp, options.maxAssociationDifference);
    for (const auto& [i, j] : m) rec.frames[i].*member = poses[j].pose;
    has = !m.empty();
    if (m.size() < rec.frames.size())
      rec.warnings.push_back(fmt::format("{}: {} of {} frames have no pose within {} s", name,
                                         rec.frames.size() - m.size(), rec.frames.size(),
                                         options.maxAssociationDifference));
    return {};
  };
  if (auto s = attach("odometry.txt", rec.hasOdometry, &RecordingFrame::odometryBase); !s) return s.error();
  if (auto s = attach("groundtruth.txt", rec.hasGroundTruth, &RecordingFrame::groundTruthCamera); !s)
    return s.error();

  // The tilt unit's reading per frame (same timestamps as rgb.txt, like odometry.txt).
  if (const fs::path tp = dir / "camera_tilt.txt"; fs::exists(tp, ec)) {
    auto list = io::readTumList(tp);
    if (!list) return list.error();
    auto entries = dropOutOfOrder(std::move(list).value(), "camera_tilt.txt", rec.warnings);
    std::vector<double> tt, tilt;
    for (const auto& e : entries) {
      char* end = nullptr;
      const double v = std::strtod(e.value.c_str(), &end);
      if (e.value.empty() || end != e.value.c_str() + e.value.size() || !std::isfinite(v) || std::abs(v) > 3.2)
        return core::fail("{}: {}: entry at t = {:.6f}: tilt '{}' is not an angle in radians", fn, tp.string(),
                          e.timestamp, e.value);
      tt.push_back(e.timestamp);
      tilt.push_back(v);
    }
    const auto m = io::associate(frameTimes, tt, options.maxAssociationDifference);
    for (const auto& [i, j] : m) rec.frames[i].cameraTilt = tilt[j];
    rec.hasCameraTilt = !m.empty();
    if (m.size() < rec.frames.size())
      rec.warnings.push_back(fmt::format("camera_tilt.txt: {} of {} frames have no tilt reading within {} s (taken "
                                         "as tilt 0)",
                                         rec.frames.size() - m.size(), rec.frames.size(),
                                         options.maxAssociationDifference));
  }

  if (fs::exists(dir / "panoramas.txt", ec)) {
    auto p = readPanoramas(dir);
    if (!p) return p.error();
    rec.panoramas = std::move(p).value();
  }
  if (fs::exists(dir / "grid.yaml", ec)) rec.gridYaml = dir / "grid.yaml";

  std::optional<core::PlatformCalibration> calibration;
  if (fs::exists(dir / "calibration.json", ec)) {
    auto c = readCalibrationJson(dir / "calibration.json");
    if (!c) return c.error();
    calibration = std::move(c).value();
    rec.hasCalibration = true;
    rec.cameraMount = calibration->rgbdMount;
    rec.cameraTiltUnit = calibration->rgbdTilt;
    rec.panoramaMount = calibration->panoramaMount;
  }

  if (options.intrinsics) {
    rec.intrinsics = *options.intrinsics;
    rec.intrinsicsSource = "--intrinsics";
  } else if (calibration) {
    rec.intrinsics = calibration->rgbd;
    rec.intrinsicsSource = "calibration.json";
  } else {
    // The folder's own name first, then its parent's (a TUM sequence unpacked into a subfolder).
    fs::path abs = fs::absolute(dir, ec);
    if (abs.filename().empty()) abs = abs.parent_path();
    for (const fs::path& p : {abs, abs.parent_path()}) {
      const std::string name = p.filename().string();
      if (auto k = tumIntrinsicsForName(name)) {
        rec.intrinsics = *k;
        const auto at = name.find("freiburg");
        rec.intrinsicsSource = fmt::format("TUM {} (folder name)", name.substr(at, 9));
        break;
      }
    }
    if (rec.intrinsicsSource.empty())
      return core::fail("{}: {}: no intrinsics: pass --intrinsics fx,fy,cx,cy (no calibration.json, and the folder "
                        "name names no TUM freiburg1/2/3 camera)",
                        fn, dir.string());
  }
  // --intrinsics may come without an image size (the CLI does not know it): take it from the first frame.
  if (rec.intrinsics.width <= 0 || rec.intrinsics.height <= 0) {
    auto first = io::readImage(rec.frames.front().rgb);
    if (!first) return first.error();
    rec.intrinsics.width = first->width;
    rec.intrinsics.height = first->height;
  }
  if (!(rec.intrinsics.fx > 0 && rec.intrinsics.fy > 0))
    return core::fail("{}: {}: intrinsics ({}) have non-positive fx/fy", fn, dir.string(), rec.intrinsicsSource);

  if (options.depthUnitsPerMetre > 0)
    rec.depthUnitsPerMetre = options.depthUnitsPerMetre;
  else if (calibration)
    rec.depthUnitsPerMetre = calibration->depthUnitsPerMetre;
  else
    rec.depthUnitsPerMetre = 5000.0;
  return rec;
}

// -------------------------------------------------------------------------------- loadFrame
core::Result<LoadedFrame> loadFrame(const RgbdRecording& recording, const RecordingFrame& frame) {
  constexpr std::string_view fn = "mapping::loadFrame()";
  std::error_code ec;
  for (const fs::path* p : {&frame.rgb, &frame.depth})
    if (!fs::exists(*p, ec)) return core::fail("{}: frame {}: {}: file not found", fn, frame.index, p->string());
  auto rgb = io::readImage(frame.rgb);
  if (!rgb) return core::fail("{}: frame {}: {}", fn, frame.index, rgb.message());
  auto raw = io::readDepthPng(frame.depth, recording.depthUnitsPerMetre);
  if (!raw) return core::fail("{}: frame {}: {}", fn, frame.index, raw.message());
  LoadedFrame out;
  const core::ImageU8& src = *rgb;
  if (src.channels == 3) {
    out.rgb = std::move(rgb).value();
  } else {
    out.rgb = core::ImageU8(src.width, src.height, 3);
    for (std::size_t i = 0; i < src.pixelCount(); ++i)
      for (int c = 0; c < 3; ++c) out.rgb.data[i * 3 + c] = src.data[i * src.channels + (src.channels == 1 ? 0 : c)];
  }
  out.depth = raw->toMetres();
  for (float& d : out.depth.data)
    if (!std::isfinite(d) || d < 0) d = 0.0f;
  if (out.rgb.width != out.depth.width || out.rgb.height != out.depth.height)
    return core::fail("{}: frame {}: {} is {}x{} but {} is {}x{}", fn, frame.index, frame.rgb.string(),
                      out.rgb.width, out.rgb.height, frame.depth.string(), out.depth.width, out.depth.height);
  const auto& k = recording.intrinsics;
  if (out.rgb.width != k.width || out.rgb.height != k.height)
    return core::fail("{}: frame {}: {} is {}x{} but the intrinsics ({}) are for {}x{}", fn, frame.index,
                      frame.rgb.string(), out.rgb.width, out.rgb.height, recording.intrinsicsSource, k.width,
                      k.height);
  return out;
}

}  // namespace bsvr::mapping
