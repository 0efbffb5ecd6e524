// mapping/mapper: superimposition of RGB-D frames (the paper, IV.E-F). Each new frame's camera pose
// is found by minimising, at once, the weighted errors of three kinds of correspondence:
//   F_s  image feature points (ORB, with depth) matched to the target frames' features; outliers
//        removed by RANSAC on a rigid 3-point model; point-to-point errors;
//   M_s  points around the laser height matched to the occupancy grid: their distance to the
//        nearest occupied cell (the grid's distance transform, bilinear) — this ties the 3D map to
//        the grid map's frame;
//   P_s  a uniform quarter sample of the frame's points (pixel stride 2 x 2, then thinned evenly
//        to pointBudget for speed) matched to the nearest points of the target frames (k-d tree,
//        nanoflann), point-to-plane errors with the targets' normals.
// Target frames are the keyframes of a short window that share the most RANSAC-inlier feature
// matches with the new frame (else the latest keyframe). Correspondences are re-found at the
// current estimate and the weighted sum (each term normalised by its count, Huber-weighted) is
// minimised by Gauss-Newton (steps 3-5) in two phases — with the wide P_s cut-off until the update is
// tiny, then with the tight one until it is tiny again — within maxIterations.
//
// Robot mode solves x, y, yaw only: the camera pose is P(x, y, yaw) * L, with L the floor's
// levelling transform (z, pitch and roll from the floor plane, FloorDetector) or, when the frame
// shows no floor, those of the prior (odometry x mount); for a camera on a tilt unit, nodding up to
// see the upper walls (often with no floor in view), its tilt is solved as a fourth unknown. Handheld mode solves all six degrees of
// freedom (no odometry: TUM hand-held sequences, the HMD). The initial guess is the prior (odometry)
// when given, else the feature RANSAC pose when it has enough inliers, else constant velocity.
#pragma once
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/Features.h"
#include "bsvr/mapping/rgbd/FloorDetector.h"

namespace bsvr::mapping {

enum class SuperimposeMode { Robot, Handheld };

struct SuperimposeOptions {
  SuperimposeMode mode = SuperimposeMode::Robot;
  double featureWeight = 1.0, mapWeight = 0.5, pointWeight = 1.0;
  // The odometry prior as a weak fourth term (robot mode, when a prior is given): the feature and
  // point terms are relative to keyframes, so on their own the keyframe chain random-walks, and
  // the grid term only holds it to within a grid cell; the localiser's pose is noisy but unbiased.
  // Cost priorWeight * (|dt|^2 + (priorSigmaXY / priorSigmaYaw)^2 dyaw^2), in the same m^2 units as
  // the per-term mean squared errors.
  double priorWeight = 0.05;
  double priorSigmaXY = 0.02, priorSigmaYawDegrees = 0.5;
  double priorSigmaTiltDegrees = 0.5;  // the tilt unit's reading (solveTilt): loose, the data decides
  // F_s: RANSAC on the pooled matches to every keyframe of the window.
  int ransacIterations = 200;
  double ransacThreshold = 0.03;  // metres
  int minFeatureInliers = 12;
  // Hand-held: below this many inliers the frame is also solved from the constant-velocity guess.
  int weakFeatureInliers = 100;
  FeatureOptions features;
  // M_s: world points with |z - laserHeight| < laserBand, matched when within maxMapDistance.
  double laserHeight = 0.25, laserBand = 0.04;
  double maxMapDistance = 0.10;
  int mapBudget = 800;
  // P_s
  int pointBudget = 2000;
  double maxPointDistance = 0.08;       // metres, first iterations
  double finalMaxPointDistance = 0.03;  // from the second half of the iterations on
  double maxNormalAngleDegrees = 30.0;
  double huber = 0.01;  // metres
  int maxIterations = 20;
  double convergedStep = 1e-4;  // metres / radians
  // Keyframes: window size, targets per frame, and the motion that makes a frame a keyframe.
  int window = 5, targets = 2;
  double keyframeDistance = 0.08;  // metres
  double keyframeAngleDegrees = 4.0;
  int keyframeStride = 4;          // pixel stride of a keyframe's k-d tree cloud
  // A result this far from its initial guess is a failed match (the frame is skipped).
  double maxCorrection = 0.30;         // metres
  double maxCorrectionDegrees = 20.0;
  int minPointPairs = 200;
};

struct SuperimposeResult {
  core::Pose worldFromCamera;
  core::Pose initialGuess;
  std::string guessSource;  // "odometry", "features", "constant velocity", "first frame"
  int featureMatches = 0, featureInliers = 0, mapPairs = 0, pointPairs = 0, iterations = 0;
  double rmsFeature = 0.0, rmsMap = 0.0, rmsPoint = 0.0;  // metres, at the solution
  std::vector<std::size_t> targets;  // frame indices of the target keyframes
  bool keyframe = false;             // became a keyframe
};

class Superimposer {
 public:
  // `grid` may be null (no M_s term, e.g. hand-held sequences without a map).
  Superimposer(const SuperimposeOptions& options, std::shared_ptr<const LikelihoodField> grid);
  ~Superimposer();
  Superimposer(Superimposer&&) noexcept;
  Superimposer& operator=(Superimposer&&) noexcept;

  // Superimposes one frame. `prior` is the odometry's camera pose (world from camera) when known;
  // `floor` (robot mode) fixes z, pitch and roll. The first frame is placed at the prior (or the
  // identity) and becomes the first keyframe. Fails (the caller skips the frame and counts why) when
  // there are too few correspondences or the result is too far from its initial guess; the state is
  // then unchanged except that the constant-velocity model coasts. In robot mode a frame with too
  // few correspondences (nothing in view overlaps the keyframes) is placed at the prior instead and
  // starts a new keyframe (guessSource says so).
  // `solveTilt` (robot mode, a frame from a camera on a tilt unit): the camera's tilt about its own x
  // axis is solved too, held loosely (priorSigmaTiltDegrees) to the guess's tilt — the floor's where
  // the frame shows one, else the unit's reading; a floor seen far off at a steep tilt, or a unit with
  // backlash, is only good to a few tenths of a degree, the walls and features in view to less.
  core::Result<SuperimposeResult> add(std::size_t frameIndex, const DepthFrame& depth,
                                      const std::vector<Feature>& features, const std::optional<core::Pose>& prior,
                                      const std::optional<FloorPlane>& floor, bool solveTilt = false);

  // Makes a frame a keyframe at a known pose without solving (used when resuming from a checkpoint).
  void addKeyframe(std::size_t frameIndex, const DepthFrame& depth, const std::vector<Feature>& features,
                   const core::Pose& worldFromCamera);
  // The motion model's two last poses (restored on resume).
  void setHistory(const std::optional<core::Pose>& previous, const std::optional<core::Pose>& last);
  std::optional<core::Pose> previousPose() const;
  std::optional<core::Pose> lastPose() const;
  std::vector<std::size_t> keyframeIndices() const;
  const SuperimposeOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace bsvr::mapping
