#include "bsvr/mapping/grid/Localizer.h"

#include <cmath>

namespace bsvr::mapping {

core::Result<Localizer> Localizer::create(const core::OccupancyGrid& map, const LocalizerOptions& options) {
  auto field = LikelihoodField::create(map, options.field);
  if (!field) return core::fail("mapping::Localizer::create(): {}", field.message());
  return assemble(std::move(field).value(), options);
}

core::Result<Localizer> Localizer::create(const core::OccupancyGrid& map, const CellHitMeans& hitMeans,
                                          const LocalizerOptions& options) {
  auto field = LikelihoodField::create(map, hitMeans, options.field);
  if (!field) return core::fail("mapping::Localizer::create(): {}", field.message());
  return assemble(std::move(field).value(), options);
}

Localizer Localizer::assemble(LikelihoodField field, const LocalizerOptions& options) {
  Localizer l;
  l.m_options = options;
  l.m_field = std::make_shared<const LikelihoodField>(std::move(field));
  l.m_filter = std::make_shared<MonteCarloLocalizer>(l.m_field, options.filter);
  l.m_matcher = std::make_shared<ScanMatcher>(l.m_field, options.matcher);
  return l;
}

void Localizer::initialize(const core::Pose& pose, const PlanarCovariance& covariance) {
  m_filter->initialize(pose, covariance);
  m_lastOdom.reset();
  m_initialized = true;
}

core::Status Localizer::initializeGlobal() {
  if (auto st = m_filter->initializeGlobal(); !st) return st;
  m_lastOdom.reset();
  m_initialized = true;
  return {};
}

core::Result<LocalizationEstimate> Localizer::update(const core::Pose& odomPose,
                                                     const std::vector<core::LaserScan>& scans) {
  if (!m_initialized) return core::fail("mapping::Localizer::update(): call initialize() or initializeGlobal() first");
  const PlanarPose odom = PlanarPose::fromPose(odomPose);
  if (!std::isfinite(odom.x + odom.y + odom.yaw))
    return core::fail("mapping::Localizer::update(): the odometry pose is not finite");
  if (m_lastOdom) m_filter->predict(*m_lastOdom, odomPose);
  m_lastOdom = odomPose;
  m_filter->correct(scans);

  ParticleEstimate pe = m_filter->estimate();
  LocalizationEstimate out;
  out.pose = pe.mean.toPose();
  out.covariance = pe.covariance;
  out.particles = pe.particles;
  const double spread = std::sqrt(pe.covariance[0] + pe.covariance[4]);
  if (m_options.useScanMatcher) {
    auto m = m_matcher->match(scans, out.pose);
    if (m) {
      out.matchScore = m->inlierShare;
      out.matchRmsDistance = m->rmsDistance;
      const PlanarPose mp = PlanarPose::fromPose(m->pose);
      const double moved = std::hypot(mp.x - pe.mean.x, mp.y - pe.mean.y);
      const double turned = std::abs(wrapAngle(mp.yaw - pe.mean.yaw));
      // Only a filter that has gathered itself can be corrected: a wide cloud's mean may sit between
      // basins, and a match from there is as likely wrong as right.
      if (m->inlierShare >= m_options.minMatchScore && moved <= m_options.maxMatchCorrection &&
          turned <= m_options.maxMatchCorrectionYaw && spread <= m_options.convergedSpread) {
        m_filter->shift(m->pose * out.pose.inverse());
        out.pose = mp.toPose();
        out.scanMatched = true;
      }
    }
  }
  out.converged = spread <= m_options.convergedSpread && (out.scanMatched || !m_options.useScanMatcher);
  return out;
}

}  // namespace bsvr::mapping
