#include "bsvr/mapping/grid/LikelihoodField.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace bsvr::mapping {

core::Result<LikelihoodField> LikelihoodField::create(const core::OccupancyGrid& grid,
                                                      const LikelihoodFieldOptions& options) {
  if (grid.empty() || grid.width() == 0 || grid.height() == 0)
    return core::fail("mapping::LikelihoodField::create(): the grid is empty");
  if (!(options.sigmaHit > 0.0) || !(options.maxDistance > 0.0) || !(options.randomRange > 0.0) ||
      options.zHit < 0.0 || options.zRand < 0.0 || options.zHit + options.zRand <= 0.0)
    return core::fail(
        "mapping::LikelihoodField::create(): options: sigmaHit, maxDistance and randomRange must be positive, zHit and "
        "zRand non-negative and not both zero (got sigmaHit {}, maxDistance {}, randomRange {}, zHit {}, zRand {})",
        options.sigmaHit, options.maxDistance, options.randomRange, options.zHit, options.zRand);
  const int w = grid.width(), h = grid.height();
  // distanceTransform measures to the nearest zero pixel: walls are 0.
  cv::Mat src(h, w, CV_8UC1);
  std::size_t occupied = 0;
  for (int y = 0; y < h; ++y) {
    auto* row = src.ptr<std::uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      const core::CellState s = grid.state(x, y);
      const bool wall = s == core::CellState::Occupied || (options.unknownIsOccupied && s == core::CellState::Unknown);
      row[x] = wall ? 0 : 255;
      occupied += wall ? 1 : 0;
    }
  }
  if (occupied == 0)
    return core::fail("mapping::LikelihoodField::create(): the {} x {} grid has no occupied cell to localise against",
                      w, h);
  cv::Mat dist;
  try {
    // DIST_MASK_PRECISE with DIST_L2 is Felzenszwalb-Huttenlocher's exact Euclidean transform.
    cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  } catch (const cv::Exception& e) {
    return core::fail("mapping::LikelihoodField::create(): distance transform failed: {}", e.what());
  }

  LikelihoodField f;
  f.m_grid = grid;
  f.m_options = options;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  f.m_distance.resize(n);
  f.m_logLikelihood.resize(n);
  const double res = grid.resolution();
  const double k = 1.0 / (2.0 * options.sigmaHit * options.sigmaHit);
  const double rand = options.zRand / options.randomRange;
  auto ll = [&](double d) { return std::log(options.zHit * std::exp(-d * d * k) + rand + 1e-300); };
  for (int y = 0; y < h; ++y) {
    const float* row = dist.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const double d = std::min(static_cast<double>(row[x]) * res, options.maxDistance);
      const std::size_t i = grid.index(x, y);
      f.m_distance[i] = static_cast<float>(d);
      f.m_logLikelihood[i] = static_cast<float>(ll(d));
    }
  }
  f.m_outsideLogLikelihood = static_cast<float>(ll(options.maxDistance));
  const double yaw = grid.origin().yaw();
  f.m_cos = std::cos(yaw);
  f.m_sin = std::sin(yaw);
  f.m_ox = grid.origin().translation().x;
  f.m_oy = grid.origin().translation().y;
  return f;
}

double LikelihoodField::distance(const glm::dvec2& world) const {
  const double dx = world.x - m_ox, dy = world.y - m_oy;
  const double r = m_grid.resolution();
  const int x = static_cast<int>(std::floor((m_cos * dx + m_sin * dy) / r));
  const int y = static_cast<int>(std::floor((-m_sin * dx + m_cos * dy) / r));
  if (!m_grid.contains(x, y)) return m_options.maxDistance;
  return m_distance[m_grid.index(x, y)];
}

double LikelihoodField::endpointLogLikelihood(const glm::dvec2& world) const {
  const double dx = world.x - m_ox, dy = world.y - m_oy;
  const double r = m_grid.resolution();
  const double u = (m_cos * dx + m_sin * dy) / r, v = (-m_sin * dx + m_cos * dy) / r;
  if (!(u >= 0.0 && v >= 0.0 && u < m_grid.width() && v < m_grid.height())) return m_outsideLogLikelihood;
  return m_logLikelihood[m_grid.index(static_cast<int>(u), static_cast<int>(v))];
}

double LikelihoodField::interpolatedDistance(const glm::dvec2& world, glm::dvec2* gradient) const {
  const double dx = world.x - m_ox, dy = world.y - m_oy;
  const double r = m_grid.resolution();
  // Cell-centre samples: sample (i, j) sits at ((i + 0.5) r, (j + 0.5) r).
  const double u = (m_cos * dx + m_sin * dy) / r - 0.5, v = (-m_sin * dx + m_cos * dy) / r - 0.5;
  if (!(u >= -1.0 && v >= -1.0 && u < m_grid.width() && v < m_grid.height())) {
    if (gradient) *gradient = glm::dvec2(0.0);
    return m_options.maxDistance;
  }
  const int i = static_cast<int>(std::floor(u)), j = static_cast<int>(std::floor(v));
  const double fu = u - i, fv = v - j;
  auto at = [&](int x, int y) -> double {
    return m_grid.contains(x, y) ? m_distance[m_grid.index(x, y)] : m_options.maxDistance;
  };
  const double d00 = at(i, j), d10 = at(i + 1, j), d01 = at(i, j + 1), d11 = at(i + 1, j + 1);
  const double d = (1 - fv) * ((1 - fu) * d00 + fu * d10) + fv * ((1 - fu) * d01 + fu * d11);
  if (gradient) {
    const double gu = ((1 - fv) * (d10 - d00) + fv * (d11 - d01)) / r;
    const double gv = ((1 - fu) * (d01 - d00) + fu * (d11 - d10)) / r;
    // Back to the world frame (the inverse of the rotation above).
    *gradient = glm::dvec2(m_cos * gu - m_sin * gv, m_sin * gu + m_cos * gv);
  }
  return d;
}

std::vector<glm::dvec2> LikelihoodField::baseEndpoints(const core::LaserScan& scan, int beamStride) {
  std::vector<glm::dvec2> pts;
  const std::size_t stride = static_cast<std::size_t>(std::max(1, beamStride));
  pts.reserve(scan.ranges.size() / stride + 1);
  for (std::size_t i = 0; i < scan.ranges.size(); i += stride) {
    if (!scan.valid(i)) continue;
    const double a = scan.angle(i), rr = scan.ranges[i];
    const glm::dvec3 p = scan.mount.apply(glm::dvec3(rr * std::cos(a), rr * std::sin(a), 0.0));
    if (std::isfinite(p.x) && std::isfinite(p.y)) pts.emplace_back(p.x, p.y);
  }
  return pts;
}

double LikelihoodField::logLikelihood(const std::vector<glm::dvec2>& basePoints, const PlanarPose& pose) const {
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double sum = 0.0;
  for (const glm::dvec2& p : basePoints)
    sum += endpointLogLikelihood({pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y});
  return sum;
}

double LikelihoodField::logLikelihood(const core::LaserScan& scan, const core::Pose& basePose, int beamStride) const {
  return logLikelihood(baseEndpoints(scan, beamStride), PlanarPose::fromPose(basePose));
}

bool LikelihoodField::isFree(const glm::dvec2& world) const {
  int x = 0, y = 0;
  if (!m_grid.worldToCell(world, x, y)) return false;
  return m_grid.state(x, y) == core::CellState::Free;
}

}  // namespace bsvr::mapping
