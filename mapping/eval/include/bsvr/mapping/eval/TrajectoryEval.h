// mapping/eval: trajectory accuracy with the TUM RGB-D benchmark's conventions, so that bsvr's
// figures can be quoted next to published ones. It owns the association of an estimated trajectory
// with ground truth by timestamp (evaluate_ate.py: io::associate, 0.02 s, optional offset added to
// the estimate's timestamps; or linear/slerp interpolation of ground truth between its samples), the
// absolute trajectory error (translation error after the least-squares rigid — optionally similarity —
// alignment of estimate onto ground truth, Horn/Umeyama), and the relative pose error of
// evaluate_rpe.py with a fixed delta (in seconds or frames).
//
// Both trajectories are "timestamp -> pose of the camera (or body) in its world"; they may be in
// different worlds (the alignment absorbs that) or in the same one (bsvr capture recordings are in the
// map frame; then the unaligned error is meaningful too and is reported as well).
//
// Statistics follow numpy as the benchmark scripts use it: std is the population standard deviation,
// median the mean of the two middle values for an even count.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/io/Tum.h"

namespace bsvr::mapping {

enum class GroundTruthAssociation {
  Nearest,      // evaluate_ate.py: io::associate, one ground-truth sample per estimated pose
  Interpolate,  // ground truth interpolated at the estimate's time between the two samples around it
};

enum class RpeDeltaUnit { Seconds, Frames };

struct TrajectoryEvalOptions {
  // Seconds; association window. Interpolate: ground truth is interpolated where the two samples
  // around the (offset) time are at most twice its median sampling interval apart, else the nearest
  // sample within maxDifference is taken, else the pose has no partner.
  double maxDifference = 0.02;
  double offset = 0.0;          // seconds added to the estimate's timestamps before association
  GroundTruthAssociation association = GroundTruthAssociation::Nearest;
  bool align = true;       // false: errors in the given frames only (alignment = identity)
  bool withScale = false;  // 7-DOF similarity alignment (monocular-style estimates)
  bool reportUnaligned = true;  // also the error without alignment (meaningful when both share a frame)
  double rpeDelta = 1.0;
  RpeDeltaUnit rpeDeltaUnit = RpeDeltaUnit::Seconds;
};

// Statistics of a set of non-negative errors.
struct ErrorStats {
  std::size_t count = 0;
  double rmse = 0.0, mean = 0.0, median = 0.0, std = 0.0, min = 0.0, max = 0.0;
};

ErrorStats computeErrorStats(std::vector<double> errors);

struct AteResult {
  std::size_t pairs = 0;                                       // associated (estimate, ground truth) pairs
  // Indices into the caller's vectors (estimated, groundTruth), by increasing time; for an
  // interpolated pair the second is the sample before the estimate's time.
  std::vector<std::pair<std::size_t, std::size_t>> matches;
  bool aligned = true;
  core::Pose alignment;  // ground truth ≈ scale * R * estimate + t (rotation R, translation t)
  double scale = 1.0;
  ErrorStats translation;        // metres, after alignment
  std::vector<double> errors;    // per pair, after alignment, in matches order
  bool hasUnaligned = false;
  ErrorStats unaligned;          // metres, alignment = identity
};

struct RpeResult {
  std::size_t pairs = 0;  // (i, j) pose pairs delta apart with ground truth at both ends
  double delta = 1.0;
  RpeDeltaUnit unit = RpeDeltaUnit::Seconds;
  ErrorStats translation;  // metres per delta
  ErrorStats rotationDeg;  // degrees per delta
};

struct TrajectoryEvalResult {
  std::filesystem::path estimatedPath, groundTruthPath;
  std::size_t estimatedPoses = 0, groundTruthPoses = 0;
  TrajectoryEvalOptions options;
  AteResult ate;
  RpeResult rpe;
};

// Errors: empty trajectory, non-finite timestamp or pose (named by index and timestamp), duplicate
// timestamps, no or fewer than 3 associated pairs (with both time ranges in the message), and with
// withScale an estimate whose associated positions all coincide (scale undefined). A rigid alignment of
// a motionless or collinear estimate is not unique, but its error is, so that is not an error: a camera
// that never moves scores the spread of the ground truth about its mean.
core::Result<AteResult> evaluateAte(const std::vector<io::TumPose>& estimated,
                                    const std::vector<io::TumPose>& groundTruth,
                                    const TrajectoryEvalOptions& options = {});

// evaluate_rpe.py with --fixed_delta and every pair (no random subsampling): for each estimated pose
// i, j is the pose closest to i + delta (in seconds or frames; pairs whose j is the last pose are
// dropped, as the script does); ground truth is the sample closest to each end and must lie within
// twice its median sampling interval. Error = ominus(ominus(E_j, E_i), ominus(G_j, G_i)) with
// ominus(a, b) = a^-1 b, i.e. (E_i^-1 E_j)(G_i^-1 G_j)^-1; its translation norm and rotation angle.
// The values are per delta (not divided by the actual time between i and j), as the script prints them.
core::Result<RpeResult> evaluateRpe(const std::vector<io::TumPose>& estimated,
                                    const std::vector<io::TumPose>& groundTruth,
                                    const TrajectoryEvalOptions& options = {});

// Reads both TUM trajectory files (io::readTumTrajectory) and runs both evaluations; messages name
// the files.
core::Result<TrajectoryEvalResult> evaluateTrajectoryFiles(const std::filesystem::path& estimated,
                                                           const std::filesystem::path& groundTruth,
                                                           const TrajectoryEvalOptions& options = {});

// The JSON the CLI prints: {"estimated","ground_truth","options",{"ate":{...},"rpe":{...}}}, field
// names as the benchmark scripts print them (rmse, mean, median, std, min, max; metres and degrees).
std::string toJson(const TrajectoryEvalResult& result, int indent = 2);

}  // namespace bsvr::mapping
