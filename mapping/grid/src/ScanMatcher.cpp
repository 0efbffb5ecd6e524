#include "bsvr/mapping/grid/ScanMatcher.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace bsvr::mapping {

ScanMatcher::ScanMatcher(std::shared_ptr<const LikelihoodField> field, const ScanMatcherOptions& options)
    : m_field(std::move(field)), m_options(options) {
  BSVR_ASSERT(m_field != nullptr, "ScanMatcher(): no likelihood field");
}

namespace {

struct Linearisation {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double cost = 0.0;     // robust cost over all points (outliers at the cap)
  double sumSqIn = 0.0;  // squared residuals of the inliers
  int inliers = 0;
};

}  // namespace

core::Result<ScanMatchResult> ScanMatcher::match(const std::vector<core::LaserScan>& scans,
                                                 const core::Pose& initial) const {
  std::vector<glm::dvec2> pts;
  for (const core::LaserScan& s : scans) {
    const auto e = LikelihoodField::baseEndpoints(s, m_options.beamStride);
    pts.insert(pts.end(), e.begin(), e.end());
  }
  const PlanarPose start = PlanarPose::fromPose(initial);
  if (!std::isfinite(start.x + start.y + start.yaw))
    return core::fail("mapping::ScanMatcher::match(): the initial pose is not finite");
  if (static_cast<int>(pts.size()) < m_options.minInliers)
    return core::fail("mapping::ScanMatcher::match(): {} valid endpoints in {} scans, need at least {}", pts.size(),
                      scans.size(), m_options.minInliers);

  const double cap = std::min(m_options.maxCorrespondenceDistance, m_field->options().maxDistance * 0.999);
  const double delta = m_options.huberDelta;
  // With sub-cell walls the residual is the distance to the wall line through the nearest wall
  // cell's mean endpoint; an endpoint is an inlier when that point is within reach.
  const bool subCell = m_field->hasWallPoints();
  auto huber = [&](double r) { return r <= delta ? 0.5 * r * r : delta * (r - 0.5 * delta); };
  auto linearise = [&](const PlanarPose& p, bool withJacobian) {
    Linearisation L;
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    for (const glm::dvec2& q : pts) {
      const glm::dvec2 w(p.x + c * q.x - s * q.y, p.y + s * q.x + c * q.y);
      glm::dvec2 grad;
      double d = 0.0, reach = 0.0;
      if (subCell) {
        d = m_field->wallDistance(w, withJacobian ? &grad : nullptr, &reach);
      } else {
        d = m_field->interpolatedDistance(w, withJacobian ? &grad : nullptr);
        reach = d;
      }
      if (reach > cap) {
        L.cost += huber(cap);
        continue;
      }
      L.cost += huber(d);
      L.sumSqIn += d * d;
      ++L.inliers;
      if (!withJacobian) continue;
      // d(world)/d(yaw) = (-s qx - c qy, c qx - s qy).
      const Eigen::Vector3d J(grad.x, grad.y, grad.x * (-s * q.x - c * q.y) + grad.y * (c * q.x - s * q.y));
      const double wt = d <= delta ? 1.0 : delta / d;
      L.H += wt * J * J.transpose();
      L.g += wt * J * d;
    }
    return L;
  };

  ScanMatchResult out;
  out.beamsUsed = static_cast<int>(pts.size());
  PlanarPose pose = start;
  Linearisation L = linearise(pose, true);
  double lambda = 1e-3;
  for (int it = 0; it < m_options.maxIterations; ++it) {
    out.iterations = it + 1;
    if (L.inliers < 3) break;
    Eigen::Matrix3d A = L.H;
    for (int k = 0; k < 3; ++k) A(k, k) += lambda * std::max(L.H(k, k), 1e-9);
    const Eigen::Vector3d step = A.ldlt().solve(-L.g);
    if (!step.allFinite()) break;
    const PlanarPose candidate{pose.x + step.x(), pose.y + step.y(), wrapAngle(pose.yaw + step.z())};
    const Linearisation C = linearise(candidate, true);
    const double stepSize = std::hypot(step.x(), step.y()) + std::abs(step.z());
    if (C.cost <= L.cost) {
      pose = candidate;
      L = C;
      lambda = std::max(lambda * 0.3, 1e-6);
      if (stepSize < m_options.convergedStep) {
        out.converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      // A rejected step this small means we sit at the minimum of the piecewise-linear field.
      if (stepSize < m_options.convergedStep || lambda > 1e6) {
        out.converged = true;
        break;
      }
    }
  }

  out.inliers = L.inliers;
  out.inlierShare = out.beamsUsed > 0 ? static_cast<double>(L.inliers) / out.beamsUsed : 0.0;
  out.rmsDistance = L.inliers > 0 ? std::sqrt(L.sumSqIn / L.inliers) : 0.0;
  out.pose = pose.toPose();
  if (L.inliers < m_options.minInliers || out.inlierShare < m_options.minInlierShare)
    return core::fail(
        "mapping::ScanMatcher::match(): only {} of {} endpoints ({:.0f} %) lie within {:.2f} m of a wall (need {} and "
        "{:.0f} %)",
        L.inliers, out.beamsUsed, 100.0 * out.inlierShare, cap, m_options.minInliers, 100.0 * m_options.minInlierShare);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(L.H);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev.minCoeff() > 1e-6 * ev.maxCoeff()) || !(ev.maxCoeff() > 0.0))
    return core::fail(
        "mapping::ScanMatcher::match(): the endpoints do not constrain x, y and yaw (eigenvalues {:.3g}, {:.3g}, {:.3g}: "
        "a single wall or a featureless corridor)",
        ev(0), ev(1), ev(2));
  const double sigma2 = L.inliers > 3 ? L.sumSqIn / (L.inliers - 3) : L.sumSqIn;
  const Eigen::Matrix3d cov = L.H.inverse() * sigma2;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) out.covariance[r * 3 + k] = cov(r, k);
  return out;
}

}  // namespace bsvr::mapping
