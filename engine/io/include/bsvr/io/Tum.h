// engine/io: the TUM RGB-D benchmark's text formats: file lists ("timestamp filename", rgb.txt and
// depth.txt), trajectories ("timestamp tx ty tz qx qy qz qw", groundtruth.txt), the benchmark's
// associate.py timestamp matching, and a whole sequence folder read and checked in one call.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

struct TumEntry {
  double timestamp = 0.0;
  std::string value;  // the rest of the line, e.g. "rgb/1305031229.528784.png"
};

struct TumPose {
  double timestamp = 0.0;
  core::Pose pose;  // camera (or mocap body) to world
};

core::Result<std::vector<TumEntry>> readTumList(const std::filesystem::path& path);
// headerComment lines are written with a leading "# ".
core::Status writeTumList(const std::filesystem::path& path, const std::vector<TumEntry>& entries,
                          std::string_view headerComment = {});
core::Result<std::vector<TumPose>> readTumTrajectory(const std::filesystem::path& path);
core::Status writeTumTrajectory(const std::filesystem::path& path, const std::vector<TumPose>& poses);

// associate.py: every pair (i, j) with |a[i] - (b[j] + offset)| < maxDifference, taken greedily by
// increasing difference among unused indices; result sorted by a's index order (first timestamp).
std::vector<std::pair<std::size_t, std::size_t>> associate(const std::vector<double>& a,
                                                           const std::vector<double>& b,
                                                           double maxDifference = 0.02,
                                                           double offset = 0.0);

struct TumFrame {
  double rgbTime = 0.0, depthTime = 0.0;
  std::filesystem::path rgb, depth;  // absolute (dir / list value)
};

struct TumSequence {
  std::filesystem::path dir;
  std::vector<TumFrame> frames;       // rgb/depth associated, sorted by rgb time
  std::vector<TumPose> groundTruth;   // empty when the folder has no groundtruth.txt
};

// Reads rgb.txt, depth.txt (and groundtruth.txt if present), associates rgb with depth and checks
// that every referenced file exists.
core::Result<TumSequence> readTumSequence(const std::filesystem::path& dir, double maxDifference = 0.02);

}  // namespace bsvr::io
