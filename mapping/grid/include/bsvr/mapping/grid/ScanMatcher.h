// mapping/grid: refines a planar pose by aligning laser endpoints with the likelihood field's
// distance transform: Gauss-Newton (Levenberg-damped) on sum w_i * d(T * p_i)^2 with bilinear
// interpolation of the distance field and a Huber weight, endpoints farther than
// maxCorrespondenceDistance from any wall being outliers. The particle filter's estimate is its
// starting point; this is what brings the pose to centimetres. A field built with sub-cell wall
// positions (LikelihoodField::hasWallPoints()) is matched point-to-line instead: the residual is the
// distance to the wall line through the nearest wall cell's mean endpoint (no cell-centre bias).
#pragma once
#include <memory>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/grid/PlanarPose.h"

namespace bsvr::mapping {

struct ScanMatcherOptions {
  int beamStride = 2;                     // use every n-th valid beam
  int maxIterations = 30;
  double maxCorrespondenceDistance = 0.3;  // metres; endpoints farther from a wall are ignored
  double huberDelta = 0.03;               // metres; residuals above it are down-weighted
  double convergedStep = 1e-4;            // metres (and radians x 1 m) of update that ends iteration
  double minInlierShare = 0.3;            // below this share of inlier beams the match fails
  int minInliers = 30;
};

struct ScanMatchResult {
  core::Pose pose;              // refined base pose
  bool converged = false;       // the update fell below convergedStep
  int iterations = 0;
  int beamsUsed = 0;            // valid endpoints considered
  int inliers = 0;              // of which within maxCorrespondenceDistance at the final pose
  double inlierShare = 0.0;     // inliers / beamsUsed
  double rmsDistance = 0.0;     // metres, RMS endpoint-to-wall distance of the inliers
  PlanarCovariance covariance{};  // (J^T W J)^-1 * residual variance, a Cramer-Rao-like spread
};

class ScanMatcher {
 public:
  ScanMatcher(std::shared_ptr<const LikelihoodField> field, const ScanMatcherOptions& options = {});

  // Fails when the scans have too few endpoints near a wall at `initial` (minInliers /
  // minInlierShare) or the normal equations are degenerate.
  core::Result<ScanMatchResult> match(const std::vector<core::LaserScan>& scans, const core::Pose& initial) const;

  const ScanMatcherOptions& options() const { return m_options; }

 private:
  std::shared_ptr<const LikelihoodField> m_field;
  ScanMatcherOptions m_options;
};

}  // namespace bsvr::mapping
