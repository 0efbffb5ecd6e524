// mapping/rgbd: an RGB-D recording as the mapper reads it — a TUM-layout folder (rgb.txt, depth.txt,
// optional groundtruth.txt) plus, for `bsvr capture` recordings, odometry.txt (the robot base's own
// pose estimate per RGB frame), calibration.json (intrinsics, camera mount, tilt unit), grid.yaml,
// panoramas.txt and, for a camera on a tilt unit, camera_tilt.txt (its reading per RGB frame). Real sequences without calibration.json take intrinsics from the caller
// (`--intrinsics`) or, for TUM benchmark folders, from the freiburg1/2/3 camera named in the folder
// name (the benchmark's published calibration); which source was used is recorded in `intrinsicsSource`.
// Frames are decoded one at a time (loadFrame), so a bad file costs one frame, not the run.
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::mapping {

struct RecordingOptions {
  std::optional<core::CameraIntrinsics> intrinsics;  // overrides calibration.json and folder names
  double depthUnitsPerMetre = 0.0;                   // 0: calibration.json's, else 5000 (TUM)
  double maxAssociationDifference = 0.02;            // seconds, rgb <-> depth (and <-> odometry)
};

struct RecordingFrame {
  std::size_t index = 0;  // position in RgbdRecording::frames
  double timestamp = 0.0;                 // the RGB image's
  std::filesystem::path rgb, depth;
  std::optional<core::Pose> odometryBase;  // odometry.txt at this timestamp (robot base, map frame)
  std::optional<core::Pose> groundTruthCamera;  // groundtruth.txt associated (camera optical frame)
  std::optional<double> cameraTilt;  // camera_tilt.txt: the tilt unit's reading (radians, + up)
};

struct RecordingPanorama {
  double timestamp = 0.0;
  std::filesystem::path image;
  core::Pose estimatedBase;  // panoramas.txt: robot base estimate when it was taken
};

struct RgbdRecording {
  std::filesystem::path dir;
  core::CameraIntrinsics intrinsics;  // colour and depth registered
  std::string intrinsicsSource;       // "calibration.json", "--intrinsics", "TUM freiburg1 (folder name)"
  double depthUnitsPerMetre = 5000.0;
  bool hasCalibration = false;        // calibration.json was read: cameraMount/panoramaMount are real
  core::Pose cameraMount;             // Camera_pos/Camera_rot (optical frame in the robot base frame)
  core::Pose panoramaMount;
  core::CameraTiltUnit cameraTiltUnit;  // calibration.json rgbd.tilt_unit, when the camera has one
  bool hasCameraTilt = false;           // camera_tilt.txt gave frames a tilt reading
  std::vector<RecordingFrame> frames;  // sorted by timestamp; rgb/depth associated
  std::vector<RecordingPanorama> panoramas;
  std::optional<std::filesystem::path> gridYaml;  // grid.yaml when present
  bool hasOdometry = false;
  bool hasGroundTruth = false;
  // Frames dropped while reading the lists (e.g. timestamps out of order, unmatched rgb), with why.
  std::vector<std::string> warnings;

  // The camera frame in the robot base frame for this frame: the mount at the frame's tilt reading.
  core::Pose mountAt(const RecordingFrame& frame) const {
    return frame.cameraTilt ? core::tiltedMount(cameraMount, *frame.cameraTilt) : cameraMount;
  }
};

// Reads the lists and calibration (not the images). Fails with one clear message (file, line,
// field) when the folder is not a recording, a list is malformed, or no intrinsics can be found.
core::Result<RgbdRecording> openRecording(const std::filesystem::path& dir, const RecordingOptions& options = {});

// The freiburg1/2/3 intrinsics (and distortion) from the TUM benchmark's published calibration, when
// `name` contains "freiburg1", "freiburg2" or "freiburg3" (e.g. "rgbd_dataset_freiburg1_rpy").
std::optional<core::CameraIntrinsics> tumIntrinsicsForName(const std::string& name);

// Parses "fx,fy,cx,cy[,k1,k2,p1,p2,k3]" for an image of width x height; the error names the field.
// A size of 0 x 0 means "not known yet": openRecording() takes it from the recording's first image.
core::Result<core::CameraIntrinsics> parseIntrinsics(const std::string& text, int width, int height);

// calibration.json as `bsvr capture` writes it (the inverse of RecordingWriter::writeCalibration).
core::Result<core::PlatformCalibration> readCalibrationJson(const std::filesystem::path& path);

struct LoadedFrame {
  core::ImageU8 rgb;    // 3 channels
  core::ImageF depth;   // metres, 0 where there is no depth (also for NaN / out-of-range values)
};
// Decodes one frame; fails (the caller skips the frame with a warning) when a file is missing or
// unreadable, the sizes of rgb and depth differ, or they differ from the intrinsics' size.
core::Result<LoadedFrame> loadFrame(const RgbdRecording& recording, const RecordingFrame& frame);

}  // namespace bsvr::mapping
