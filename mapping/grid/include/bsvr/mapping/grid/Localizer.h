// mapping/grid: the robot's self-localisation as the capture session calls it at ~10 Hz: the
// Monte-Carlo filter keeps a robust belief from odometry and lasers, and the scan matcher refines
// its mean to centimetres. A match that is accepted re-centres the particle cloud on the matched
// pose (the cloud's spread is kept), so the filter tracks at the matcher's accuracy while staying
// able to recover when matches fail.
#pragma once
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/grid/MonteCarloLocalizer.h"
#include "bsvr/mapping/grid/PlanarPose.h"
#include "bsvr/mapping/grid/ScanMatcher.h"

namespace bsvr::mapping {

struct LocalizerOptions {
  LikelihoodFieldOptions field;
  MonteCarloLocalizerOptions filter;
  ScanMatcherOptions matcher;
  bool useScanMatcher = true;
  // A match is accepted only when it moves the filter's mean by at most this much (larger jumps are
  // more likely a wrong basin than a correction) and its inlier share is at least minMatchScore.
  double maxMatchCorrection = 0.25;     // metres
  double maxMatchCorrectionYaw = 0.15;  // radians
  double minMatchScore = 0.5;
  // The estimate counts as converged when the cloud's position std-dev is below this and a match was
  // accepted (or the matcher is off).
  double convergedSpread = 0.15;  // metres
};

struct LocalizationEstimate {
  core::Pose pose;                 // base pose in the map frame
  PlanarCovariance covariance{};   // the particle cloud's covariance (x, y, yaw)
  bool converged = false;
  bool scanMatched = false;        // this update's pose comes from an accepted scan match
  double matchScore = 0.0;         // inlier share of the last match (0 when none)
  double matchRmsDistance = 0.0;   // metres
  std::size_t particles = 0;
};

class Localizer {
 public:
  // Fails when the map has no occupied cell (see LikelihoodField::create()).
  static core::Result<Localizer> create(const core::OccupancyGrid& map, const LocalizerOptions& options = {});
  // With the mapper's sub-cell wall positions (GridMapper::hitMeans()): the filter weighs particles
  // on the grid as above, the scan matcher refines point-to-line against the mean endpoints.
  static core::Result<Localizer> create(const core::OccupancyGrid& map, const CellHitMeans& hitMeans,
                                        const LocalizerOptions& options = {});

  // Starts tracking at `pose` (map frame) with the given uncertainty.
  void initialize(const core::Pose& pose, const PlanarCovariance& covariance);
  // Global localisation: particles over the whole free space. Fails when the map has no free cell.
  core::Status initializeGlobal();

  // One step: odomPose is the odometry's current pose (its own frame; the first call after an
  // initialise only records it), scans are this step's laser scans. Fails when not initialised.
  // Scans with no usable beam give a prediction-only estimate (scanMatched = false).
  core::Result<LocalizationEstimate> update(const core::Pose& odomPose, const std::vector<core::LaserScan>& scans);

  const LikelihoodField& field() const { return *m_field; }
  const MonteCarloLocalizer& filter() const { return *m_filter; }
  const LocalizerOptions& options() const { return m_options; }

 private:
  Localizer() = default;
  static Localizer assemble(LikelihoodField field, const LocalizerOptions& options);

  LocalizerOptions m_options;
  std::shared_ptr<const LikelihoodField> m_field;
  std::shared_ptr<MonteCarloLocalizer> m_filter;
  std::shared_ptr<ScanMatcher> m_matcher;
  std::optional<core::Pose> m_lastOdom;
  bool m_initialized = false;
};

}  // namespace bsvr::mapping
