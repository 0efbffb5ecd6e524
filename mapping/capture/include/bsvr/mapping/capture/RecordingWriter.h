// mapping/capture: writes a capture recording in the TUM RGB-D layout, frame by frame, so that a
// cancelled or crashed run leaves a recording that is complete up to the last frame written: every
// list line is flushed after its files are on disk, and a frame's files are written to temporaries and
// renamed before its line is appended.
//
// Layout (REC/): rgb/<t>.png, depth/<t>.png (16-bit, 5000 per metre), rgb.txt, depth.txt,
// groundtruth.txt (true camera optical-frame poses, TUM "t tx ty tz qx qy qz qw"), odometry.txt (the
// robot base's own estimate from localisation), robot_groundtruth.txt (the true base pose),
// scans.txt ("t sensor angle_min angle_increment range_min range_max n r0 r1 ..."), panoramas/<t>.png
// with panoramas.txt ("t file tx ty tz qx qy qz qw", the robot base's estimated pose), camera_tilt.txt
// ("t tilt", radians, when the camera has a tilt unit: its reading per RGB frame), and the
// files written once: calibration.json, grid.pgm + grid.yaml, route.json, recording.json.
#pragma once
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::mapping {

class RecordingWriter {
 public:
  // Creates REC/ with rgb/, depth/, panoramas/ and empty lists with TUM headers. Fails when REC exists
  // and is not empty (a recording is never mixed with an older one).
  static core::Result<std::unique_ptr<RecordingWriter>> create(const std::filesystem::path& dir);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // One RGB-D frame with the poses at its timestamp. trueBase empty = no ground truth (a real robot).
  // A frame with a tilt reading (frame.tilt) also gets a line in camera_tilt.txt; the ground truth
  // is the camera at trueTilt (the platform's true tilt), else at the reading.
  core::Status addRgbd(const core::RgbdFrame& frame, const core::Pose& estimatedBase,
                       const std::optional<core::Pose>& trueBase, const core::Pose& cameraMount,
                       double depthUnitsPerMetre, const std::optional<double>& trueTilt = std::nullopt);
  core::Status addScan(const core::LaserScan& scan);
  core::Status addPanorama(const core::Panorama& panorama, const core::Pose& estimatedBase);
  core::Status writeCalibration(const core::PlatformCalibration& calibration);

  std::size_t rgbdFrames() const { return m_rgbdFrames; }
  std::size_t panoramas() const { return m_panoramas; }
  const std::filesystem::path& dir() const { return m_dir; }

  // "1305031102.175304" style names: fixed 6 decimals, as the TUM benchmark writes them.
  static std::string timestampName(double t);

 private:
  RecordingWriter() = default;
  struct List;
  core::Status append(List& list, const std::string& line);

  std::filesystem::path m_dir;
  std::unique_ptr<List> m_rgb, m_depth, m_groundtruth, m_odometry, m_robotTruth, m_scans, m_panoramaList;
  std::unique_ptr<List> m_tilt;  // camera_tilt.txt, made with the first tilted frame
  std::size_t m_rgbdFrames = 0;
  std::size_t m_panoramas = 0;
};

// "t tx ty tz qx qy qz qw" with the TUM benchmark's precision.
std::string tumPoseLine(double t, const core::Pose& pose);

}  // namespace bsvr::mapping
