#include "bsvr/mapping/grid/LikelihoodField.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/vec2.hpp>

namespace bsvr::mapping {

core::Result<LikelihoodField> LikelihoodField::create(const core::OccupancyGrid& grid,
                                                      const LikelihoodFieldOptions& options) {
  return build(grid, nullptr, options);
}

CellHitMeans boundaryHitMeans(const core::OccupancyGrid& grid) {
  CellHitMeans means(static_cast<std::size_t>(grid.width()) * static_cast<std::size_t>(grid.height()), glm::vec3(0.0f));
  const int dx[4] = {-1, 1, 0, 0}, dy[4] = {0, 0, -1, 1};
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.state(x, y) != core::CellState::Occupied) continue;
      glm::vec2 sum(0.0f);
      int n = 0;
      for (int k = 0; k < 4; ++k) {
        const int nx = x + dx[k], ny = y + dy[k];
        if (!grid.contains(nx, ny) || grid.state(nx, ny) != core::CellState::Free) continue;
        sum += glm::vec2(0.5f + 0.5f * static_cast<float>(dx[k]), 0.5f + 0.5f * static_cast<float>(dy[k]));
        ++n;
      }
      if (n > 0) means[grid.index(x, y)] = glm::vec3(sum / static_cast<float>(n), static_cast<float>(n));
    }
  return means;
}

core::Result<LikelihoodField> LikelihoodField::create(const core::OccupancyGrid& grid, const CellHitMeans& hitMeans,
                                                      const LikelihoodFieldOptions& options) {
  const std::size_t cells = static_cast<std::size_t>(grid.width()) * grid.height();
  if (hitMeans.size() != cells)
    return core::fail("mapping::LikelihoodField::create(): {} hit means for a {} x {} grid ({} cells)", hitMeans.size(),
                      grid.width(), grid.height(), cells);
  return build(grid, &hitMeans, options);
}

core::Result<LikelihoodField> LikelihoodField::build(const core::OccupancyGrid& grid, const CellHitMeans* hitMeans,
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
  if (hitMeans) {
    // Nearest wall cell of every cell: the labelled (5x5-mask) transform gives each wall pixel its own
    // label and every pixel the label of its nearest wall pixel.
    cv::Mat approx, labels;
    try {
      cv::distanceTransform(src, approx, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    } catch (const cv::Exception& e) {
      return core::fail("mapping::LikelihoodField::create(): labelled distance transform failed: {}", e.what());
    }
    std::vector<std::int32_t> labelToWall;
    std::vector<glm::ivec2> wallXY;
    for (int y = 0; y < h; ++y) {
      const auto* row = src.ptr<std::uint8_t>(y);
      const auto* lab = labels.ptr<std::int32_t>(y);
      for (int x = 0; x < w; ++x) {
        if (row[x] != 0) continue;
        const auto k = static_cast<std::int32_t>(wallXY.size());
        wallXY.emplace_back(x, y);
        if (lab[x] >= static_cast<std::int32_t>(labelToWall.size())) labelToWall.resize(lab[x] + 1, -1);
        labelToWall[lab[x]] = k;
      }
    }
    f.m_nearestWall.resize(n, -1);
    for (int y = 0; y < h; ++y) {
      const auto* lab = labels.ptr<std::int32_t>(y);
      for (int x = 0; x < w; ++x) {
        const std::int32_t l = lab[x];
        f.m_nearestWall[grid.index(x, y)] =
            l >= 0 && l < static_cast<std::int32_t>(labelToWall.size()) ? labelToWall[l] : -1;
      }
    }
    // Point and normal of each wall cell: the hit-weighted mean and principal axes of the mean hits
    // around it (cell units). A line-like neighbourhood (the smaller eigenvalue well below the
    // larger) gives the normal; a corner or a lone cell keeps its own mean (or centre) without one.
    const int r = std::max(1, static_cast<int>(std::ceil(options.wallFitRadius / res - 1e-9)));
    const double r2 = (options.wallFitRadius / res) * (options.wallFitRadius / res);
    f.m_wallPoint.resize(wallXY.size());
    f.m_wallNormal.assign(wallXY.size(), glm::dvec2(0.0));
    auto toWorld = [&](double u, double v) {
      const double gx = u * res, gy = v * res;
      return glm::dvec2(f.m_ox + f.m_cos * gx - f.m_sin * gy, f.m_oy + f.m_sin * gx + f.m_cos * gy);
    };
    for (std::size_t k = 0; k < wallXY.size(); ++k) {
      const glm::ivec2 c = wallXY[k];
      const glm::vec3 own = (*hitMeans)[grid.index(c.x, c.y)];
      const glm::dvec2 ownPoint = own.z > 0.0f ? glm::dvec2(c.x + own.x, c.y + own.y) : glm::dvec2(c.x + 0.5, c.y + 0.5);
      f.m_wallPoint[k] = toWorld(ownPoint.x, ownPoint.y);
      glm::dvec2 sum(0.0);
      double sxx = 0, sxy = 0, syy = 0, wsum = 0;
      int cells = 0;
      for (int y = std::max(0, c.y - r); y <= std::min(h - 1, c.y + r); ++y)
        for (int x = std::max(0, c.x - r); x <= std::min(w - 1, c.x + r); ++x) {
          const glm::vec3 m = (*hitMeans)[grid.index(x, y)];
          if (!(m.z > 0.0f)) continue;
          const glm::dvec2 p(x + m.x - ownPoint.x, y + m.y - ownPoint.y);
          if (p.x * p.x + p.y * p.y > r2) continue;
          const double wt = m.z;
          sum += wt * p;
          sxx += wt * p.x * p.x;
          sxy += wt * p.x * p.y;
          syy += wt * p.y * p.y;
          wsum += wt;
          ++cells;
        }
      if (cells < 3 || !(wsum > 0.0)) continue;
      const glm::dvec2 mean = sum / wsum;
      const double a = sxx / wsum - mean.x * mean.x, b = sxy / wsum - mean.x * mean.y, d = syy / wsum - mean.y * mean.y;
      const double disc = std::sqrt(std::max(0.0, 0.25 * (a - d) * (a - d) + b * b));
      const double lMax = 0.5 * (a + d) + disc, lMin = 0.5 * (a + d) - disc;
      if (!(lMax > 0.0) || lMin > 0.5 * lMax) continue;
      // Eigenvector of lMin.
      const glm::dvec2 nrm = std::abs(b) > 1e-12 ? glm::dvec2(b, lMin - a) : (a < d ? glm::dvec2(1, 0) : glm::dvec2(0, 1));
      const double len = std::hypot(nrm.x, nrm.y);
      if (!(len > 0.0)) continue;
      const glm::dvec2 gn = nrm / len;  // grid frame; rotate to the world
      f.m_wallNormal[k] = glm::dvec2(f.m_cos * gn.x - f.m_sin * gn.y, f.m_sin * gn.x + f.m_cos * gn.y);
      f.m_wallPoint[k] = toWorld(ownPoint.x + mean.x, ownPoint.y + mean.y);
    }
  }
  return f;
}

double LikelihoodField::wallDistance(const glm::dvec2& world, glm::dvec2* gradient, double* pointDistance) const {
  if (m_nearestWall.empty()) {
    const double d = interpolatedDistance(world, gradient);
    if (pointDistance) *pointDistance = d;
    return d;
  }
  const double dx = world.x - m_ox, dy = world.y - m_oy;
  const double r = m_grid.resolution();
  const int x = static_cast<int>(std::floor((m_cos * dx + m_sin * dy) / r));
  const int y = static_cast<int>(std::floor((-m_sin * dx + m_cos * dy) / r));
  const std::int32_t k = m_grid.contains(x, y) ? m_nearestWall[m_grid.index(x, y)] : -1;
  if (k < 0) {
    if (gradient) *gradient = glm::dvec2(0.0);
    if (pointDistance) *pointDistance = m_options.maxDistance;
    return m_options.maxDistance;
  }
  const glm::dvec2 diff = world - m_wallPoint[k];
  const double e = std::hypot(diff.x, diff.y);
  if (pointDistance) *pointDistance = e;
  const glm::dvec2 n = m_wallNormal[k];
  if (n.x != 0.0 || n.y != 0.0) {
    const double s = n.x * diff.x + n.y * diff.y;
    if (gradient) *gradient = s >= 0.0 ? n : -n;
    return std::abs(s);
  }
  if (gradient) *gradient = e > 1e-12 ? diff / e : glm::dvec2(0.0);
  return e;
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
