#include "bsvr/mapping/capture/RecordingWriter.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include "bsvr/io/Image.h"

namespace bsvr::mapping {
namespace fs = std::filesystem;

namespace {
constexpr std::string_view kFn = "mapping::RecordingWriter";

nlohmann::json poseJson(const core::Pose& p) {
  const auto& t = p.translation();
  const auto& q = p.rotation();
  return {{"translation", {t.x, t.y, t.z}}, {"rotation_xyzw", {q.x, q.y, q.z, q.w}}};
}

nlohmann::json intrinsicsJson(const core::CameraIntrinsics& k) {
  const auto& d = k.distortion;
  return {{"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy},
          {"distortion_opencv", {d.k1, d.k2, d.p1, d.p2, d.k3, d.k4, d.k5, d.k6}}};
}
}  // namespace

struct RecordingWriter::List {
  fs::path path;
  std::FILE* file = nullptr;
  ~List() {
    if (file) std::fclose(file);
  }
};

std::string tumPoseLine(double t, const core::Pose& pose) {
  const auto& p = pose.translation();
  const auto& q = pose.rotation();
  return fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} {:.9f} {:.9f} {:.9f} {:.9f}", t, p.x, p.y, p.z, q.x, q.y, q.z, q.w);
}

std::string RecordingWriter::timestampName(double t) { return fmt::format("{:.6f}", t); }

core::Result<std::unique_ptr<RecordingWriter>> RecordingWriter::create(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    return core::fail("{}: {}: folder exists and is not empty; choose a new output folder", kFn, dir.string());
  for (const char* sub : {"rgb", "depth", "panoramas"}) {
    fs::create_directories(dir / sub, ec);
    if (ec) return core::fail("{}: {}: cannot create {}/: {}", kFn, dir.string(), sub, ec.message());
  }
  std::unique_ptr<RecordingWriter> w(new RecordingWriter());
  w->m_dir = dir;
  struct Spec {
    std::unique_ptr<List>* list;
    const char* name;
    const char* header;
  };
  const Spec specs[] = {
      {&w->m_rgb, "rgb.txt", "# color images\n# file: 'bsvr capture'\n# timestamp filename\n"},
      {&w->m_depth, "depth.txt", "# depth maps\n# file: 'bsvr capture'\n# timestamp filename\n"},
      {&w->m_groundtruth, "groundtruth.txt",
       "# ground truth trajectory (camera optical frame in the map frame)\n# file: 'bsvr capture'\n# timestamp tx ty tz qx qy qz qw\n"},
      {&w->m_odometry, "odometry.txt",
       "# robot base pose estimated by the robot (localisation on the grid)\n# timestamp tx ty tz qx qy qz qw\n"},
      {&w->m_robotTruth, "robot_groundtruth.txt", "# true robot base pose\n# timestamp tx ty tz qx qy qz qw\n"},
      {&w->m_scans, "scans.txt",
       "# laser scans\n# timestamp sensor angle_min angle_increment range_min range_max n r_0 ... r_n-1 (nan = no return)\n"},
      {&w->m_panoramaList, "panoramas.txt",
       "# equirectangular panoramas\n# timestamp filename tx ty tz qx qy qz qw (robot base, estimated)\n"},
  };
  for (const Spec& s : specs) {
    auto list = std::make_unique<List>();
    list->path = dir / s.name;
    list->file = std::fopen(list->path.c_str(), "w");
    if (!list->file) return core::fail("{}: {}: cannot write: {}", kFn, list->path.string(), std::strerror(errno));
    std::fputs(s.header, list->file);
    std::fflush(list->file);
    *s.list = std::move(list);
  }
  return w;
}

RecordingWriter::~RecordingWriter() = default;

core::Status RecordingWriter::append(List& list, const std::string& line) {
  if (std::fputs(line.c_str(), list.file) < 0 || std::fputc('\n', list.file) == EOF || std::fflush(list.file) != 0)
    return core::fail("{}: {}: write failed: {}", kFn, list.path.string(), std::strerror(errno));
  return {};
}

core::Status RecordingWriter::addRgbd(const core::RgbdFrame& frame, const core::Pose& estimatedBase,
                                      const std::optional<core::Pose>& trueBase, const core::Pose& cameraMount,
                                      double depthUnitsPerMetre, const std::optional<double>& trueTilt) {
  const std::string name = timestampName(frame.timestamp) + ".png";
  // io::writePng writes a temporary and renames, so a file named in a list is always whole.
  if (core::Status s = io::writePng(frame.rgb, m_dir / "rgb" / name); !s) return s;
  if (core::Status s = io::writeDepthPng(core::DepthImage16::fromMetres(frame.depth, depthUnitsPerMetre),
                                         m_dir / "depth" / name);
      !s)
    return s;
  const std::string t = timestampName(frame.timestamp);
  if (frame.tilt) {
    if (!std::isfinite(*frame.tilt))
      return core::fail("{}: frame {}: the camera tilt reading is not finite", kFn, t);
    if (!m_tilt) {  // made with the first tilted frame: a fixed camera's recording has no such file
      auto list = std::make_unique<List>();
      list->path = m_dir / "camera_tilt.txt";
      list->file = std::fopen(list->path.c_str(), "w");
      if (!list->file) return core::fail("{}: {}: cannot write: {}", kFn, list->path.string(), std::strerror(errno));
      std::fputs("# RGB-D camera tilt unit reading per RGB frame (radians, + up, about the camera's x axis from its "
                 "calibrated mount)\n# timestamp tilt\n",
                 list->file);
      m_tilt = std::move(list);
    }
  }
  const core::Pose trueMount = core::tiltedMount(cameraMount, trueTilt ? *trueTilt : frame.tilt.value_or(0.0));
  if (trueBase) {
    if (core::Status s = append(*m_groundtruth, tumPoseLine(frame.timestamp, *trueBase * trueMount)); !s) return s;
    if (core::Status s = append(*m_robotTruth, tumPoseLine(frame.timestamp, *trueBase)); !s) return s;
  }
  if (core::Status s = append(*m_odometry, tumPoseLine(frame.timestamp, estimatedBase)); !s) return s;
  if (frame.tilt)
    if (core::Status s = append(*m_tilt, fmt::format("{} {:.9f}", t, *frame.tilt)); !s) return s;
  if (core::Status s = append(*m_depth, t + " depth/" + name); !s) return s;
  if (core::Status s = append(*m_rgb, t + " rgb/" + name); !s) return s;
  ++m_rgbdFrames;
  return {};
}

core::Status RecordingWriter::addScan(const core::LaserScan& scan) {
  std::string line = fmt::format("{:.6f} {} {:.9f} {:.9f} {:.3f} {:.3f} {}", scan.timestamp,
                                 scan.sensor.empty() ? "laser" : scan.sensor, scan.angleMin, scan.angleIncrement,
                                 scan.rangeMin, scan.rangeMax, scan.ranges.size());
  line.reserve(line.size() + scan.ranges.size() * 7);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i)
    line += scan.valid(i) ? fmt::format(" {:.4f}", scan.ranges[i]) : std::string(" nan");
  return append(*m_scans, line);
}

core::Status RecordingWriter::addPanorama(const core::Panorama& panorama, const core::Pose& estimatedBase) {
  const std::string name = timestampName(panorama.timestamp) + ".png";
  if (core::Status s = io::writePng(panorama.image, m_dir / "panoramas" / name); !s) return s;
  const std::string pose = tumPoseLine(panorama.timestamp, estimatedBase);
  if (core::Status s = append(*m_panoramaList, timestampName(panorama.timestamp) + " panoramas/" + name +
                                                   pose.substr(pose.find(' ')));
      !s)
    return s;
  ++m_panoramas;
  return {};
}

core::Status RecordingWriter::writeCalibration(const core::PlatformCalibration& c) {
  nlohmann::json j;
  j["version"] = 1;
  j["rgbd"] = {{"intrinsics", intrinsicsJson(c.rgbd)}, {"mount", poseJson(c.rgbdMount)},
               {"depth_units_per_metre", c.depthUnitsPerMetre},
               {"frame", "OpenCV optical frame (x right, y down, z forward) in the robot base frame"}};
  if (c.rgbdTilt.present)
    j["rgbd"]["tilt_unit"] = {{"min_rad", c.rgbdTilt.min},
                              {"max_rad", c.rgbdTilt.max},
                              {"rate_radps", c.rgbdTilt.rate},
                              {"encoder_step_rad", c.rgbdTilt.encoderStep},
                              {"axis", "the camera's x axis through the optical centre; + looks up; mount is at 0"}};
  j["panorama"] = {{"mount", poseJson(c.panoramaMount)},
                   {"projection", "equirectangular; azimuth 0 = camera +x at the centre column, increasing to the "
                                  "left; elevation +90 deg at row 0"}};
  j["lasers"] = nlohmann::json::array();
  for (const core::LaserScan& l : c.lasers)
    j["lasers"].push_back({{"sensor", l.sensor}, {"mount", poseJson(l.mount)}, {"angle_min", l.angleMin},
                           {"angle_increment", l.angleIncrement}, {"range_min", l.rangeMin},
                           {"range_max", l.rangeMax}, {"beams", l.ranges.size()}});
  j["limits"] = {{"max_speed_mps", c.maxSpeed}, {"max_turn_rate_radps", c.maxTurnRate}};
  j["base_frame"] = "x forward, y left, z up, origin on the floor between the wheels";
  const fs::path path = m_dir / "calibration.json";
  const fs::path tmp = m_dir / "calibration.json.tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) return core::fail("{}: {}: write failed", kFn, tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return core::fail("{}: {}: {}", kFn, path.string(), ec.message());
  return {};
}

}  // namespace bsvr::mapping
