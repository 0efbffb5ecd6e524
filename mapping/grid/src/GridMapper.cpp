#include "bsvr/mapping/grid/GridMapper.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bsvr::mapping {

namespace {

// Clips the segment a + t (b - a), t in [0, 1], to the box [0, w] x [0, h] (cell units, Liang-Barsky).
bool clipSegment(double ax, double ay, double bx, double by, double w, double h, double& t0, double& t1) {
  t0 = 0.0;
  t1 = 1.0;
  const double dx = bx - ax, dy = by - ay;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {ax, w - ax, ay, h - ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double r = q[i] / p[i];
    if (p[i] < 0.0) {
      if (r > t1) return false;
      t0 = std::max(t0, r);
    } else {
      if (r < t0) return false;
      t1 = std::min(t1, r);
    }
  }
  return t0 <= t1;
}

}  // namespace

GridMapper::GridMapper(const GridMapperOptions& options) : m_options(options) {
  BSVR_ASSERT(options.resolution > 0.0, "GridMapper(): resolution must be positive");
  if (options.fixedBounds) {
    const auto& b = *options.fixedBounds;
    BSVR_ASSERT(b.max.x > b.min.x && b.max.y > b.min.y, "GridMapper(): fixed bounds are empty");
    const int w = static_cast<int>(std::ceil((b.max.x - b.min.x) / options.resolution - 1e-9));
    const int h = static_cast<int>(std::ceil((b.max.y - b.min.y) / options.resolution - 1e-9));
    m_grid = core::OccupancyGrid(w, h, options.resolution, core::Pose::fromXYYaw(b.min.x, b.min.y, 0.0));
    resetHitMeans();
  }
}

void GridMapper::resetHitMeans() {
  if (!m_options.trackHitMeans) return;
  const std::size_t n = static_cast<std::size_t>(m_grid.width()) * m_grid.height();
  m_hitMean.assign(n, glm::vec3(0.0f));
}

core::Status GridMapper::ensureContains(const glm::dvec2& lo, const glm::dvec2& hi) {
  if (m_options.fixedBounds) return {};
  const double res = m_options.resolution;
  if (m_grid.empty()) {
    const glm::dvec2 c = (lo + hi) * 0.5;
    const double half = std::max({m_options.initialHalfExtent, (hi.x - lo.x) * 0.5 + m_options.growthMargin,
                                  (hi.y - lo.y) * 0.5 + m_options.growthMargin});
    // Origin on a multiple of the resolution, so maps of the same place line up cell for cell.
    const double ox = std::floor((c.x - half) / res) * res, oy = std::floor((c.y - half) / res) * res;
    const int n = static_cast<int>(std::ceil(2.0 * half / res)) + 1;
    if (n * res > m_options.maxExtent)
      return core::fail("mapping::GridMapper::integrate(): scan spans {:.1f} m, beyond maxExtent {:.1f} m", 2.0 * half,
                        m_options.maxExtent);
    m_grid = core::OccupancyGrid(n, n, res, core::Pose::fromXYYaw(ox, oy, 0.0));
    resetHitMeans();
    return {};
  }
  const double ox = m_grid.origin().translation().x, oy = m_grid.origin().translation().y;
  const double ex = ox + m_grid.width() * res, ey = oy + m_grid.height() * res;
  if (lo.x >= ox && lo.y >= oy && hi.x < ex && hi.y < ey) return {};
  const double margin = m_options.growthMargin;
  // Grow in whole cells so existing cells keep their world position.
  const int addLeft = lo.x < ox ? static_cast<int>(std::ceil((ox - lo.x + margin) / res)) : 0;
  const int addBottom = lo.y < oy ? static_cast<int>(std::ceil((oy - lo.y + margin) / res)) : 0;
  const int addRight = hi.x >= ex ? static_cast<int>(std::ceil((hi.x - ex + margin) / res)) : 0;
  const int addTop = hi.y >= ey ? static_cast<int>(std::ceil((hi.y - ey + margin) / res)) : 0;
  const int w = m_grid.width() + addLeft + addRight, h = m_grid.height() + addBottom + addTop;
  if (std::max(w, h) * res > m_options.maxExtent)
    return core::fail(
        "mapping::GridMapper::integrate(): the scan at ({:.1f}, {:.1f})..({:.1f}, {:.1f}) would grow the map to "
        "{:.1f} x {:.1f} m, beyond maxExtent {:.1f} m",
        lo.x, lo.y, hi.x, hi.y, w * res, h * res, m_options.maxExtent);
  core::OccupancyGrid grown(w, h, res, core::Pose::fromXYYaw(ox - addLeft * res, oy - addBottom * res, 0.0));
  grown.occupiedThresh = m_grid.occupiedThresh;
  grown.freeThresh = m_grid.freeThresh;
  for (int y = 0; y < m_grid.height(); ++y)
    for (int x = 0; x < m_grid.width(); ++x) grown.setLogOdds(x + addLeft, y + addBottom, m_grid.logOdds(x, y));
  if (m_options.trackHitMeans) {
    std::vector<glm::vec3> mean(static_cast<std::size_t>(w) * h, glm::vec3(0.0f));
    for (int y = 0; y < m_grid.height(); ++y)
      for (int x = 0; x < m_grid.width(); ++x) mean[grown.index(x + addLeft, y + addBottom)] = m_hitMean[m_grid.index(x, y)];
    m_hitMean = std::move(mean);
  }
  m_grid = std::move(grown);
  return {};
}

core::Status GridMapper::integrate(const core::LaserScan& scan, const core::Pose& basePose) {
  const std::size_t n = scan.ranges.size();
  if (n == 0) return {};
  const core::Pose sensor = core::Pose::fromXYYaw(basePose.translation().x, basePose.translation().y, basePose.yaw()) *
                            scan.mount;
  const glm::dvec2 origin(sensor.translation().x, sensor.translation().y);
  if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(sensor.yaw()))
    return core::fail("mapping::GridMapper::integrate(): scan '{}': the sensor pose is not finite", scan.sensor);
  const double clear = std::min(m_options.noReturnClearRange, scan.rangeMax);

  struct Beam {
    glm::dvec2 end;
    bool hit;
  };
  std::vector<Beam> beams;
  beams.reserve(n);
  glm::dvec2 lo = origin, hi = origin;
  for (std::size_t i = 0; i < n; ++i) {
    const float r = scan.ranges[i];
    bool hit = scan.valid(i);
    double len = r;
    if (!hit) {
      // NaN, below rangeMin (too near to tell anything) or beyond rangeMax (no return): only a beam
      // that went out without a return clears space.
      if (!(r > scan.rangeMax)) continue;
      if (clear <= 0.0) continue;
      len = clear;
    }
    const double a = scan.angle(i);
    const glm::dvec3 e = sensor.apply(glm::dvec3(len * std::cos(a), len * std::sin(a), 0.0));
    beams.push_back({{e.x, e.y}, hit});
    lo = glm::min(lo, beams.back().end);
    hi = glm::max(hi, beams.back().end);
  }
  if (beams.empty()) {
    ++m_scans;
    return {};
  }
  if (auto st = ensureContains(lo, hi); !st) return st;
  ++m_scans;
  for (const Beam& b : beams) {
    traceBeam(origin, b.end, b.hit, glm::length(b.end - origin) - (b.hit ? m_options.freeStopShort : 0.0));
    ++m_beams;
  }
  return {};
}

void GridMapper::traceBeam(const glm::dvec2& from, const glm::dvec2& to, bool hit, double freeLength) {
  const double res = m_grid.resolution();
  // The mapper's grids are axis-aligned, so the grid frame is a translation.
  const double ox = m_grid.origin().translation().x, oy = m_grid.origin().translation().y;
  const double ax = (from.x - ox) / res, ay = (from.y - oy) / res;
  const double bx = (to.x - ox) / res, by = (to.y - oy) / res;
  const double W = m_grid.width(), H = m_grid.height();
  double t0 = 0.0, t1 = 1.0;
  if (!clipSegment(ax, ay, bx, by, W, H, t0, t1)) return;
  const bool endInside = t1 >= 1.0;
  const double dx = bx - ax, dy = by - ay;
  const double lenCells = std::hypot(dx, dy);
  const float lFree = m_options.logOddsFree, lOcc = m_options.logOddsOccupied;
  const float lMin = m_options.logOddsMin, lMax = m_options.logOddsMax;
  const double freeT = lenCells > 0.0 ? std::max(0.0, freeLength / res) / lenCells : 0.0;  // in segment units

  const int endX = static_cast<int>(std::floor(bx)), endY = static_cast<int>(std::floor(by));
  if (lenCells > 0.0) {
    // Amanatides-Woo traversal from the clipped start, in segment units t.
    const double sx = ax + t0 * dx, sy = ay + t0 * dy;
    int x = std::clamp(static_cast<int>(std::floor(sx)), 0, m_grid.width() - 1);
    int y = std::clamp(static_cast<int>(std::floor(sy)), 0, m_grid.height() - 1);
    const int stepX = dx > 0 ? 1 : -1, stepY = dy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double tDeltaX = dx != 0 ? std::abs(1.0 / dx) : inf, tDeltaY = dy != 0 ? std::abs(1.0 / dy) : inf;
    double tMaxX = dx != 0 ? t0 + (dx > 0 ? (x + 1 - sx) : (sx - x)) * tDeltaX : inf;
    double tMaxY = dy != 0 ? t0 + (dy > 0 ? (y + 1 - sy) : (sy - y)) * tDeltaY : inf;
    double t = t0;
    while (t < t1 && m_grid.contains(x, y)) {
      if (hit && endInside && x == endX && y == endY) break;
      if (t <= freeT) m_grid.addLogOdds(x, y, lFree, lMin, lMax);
      if (tMaxX < tMaxY) {
        t = tMaxX;
        tMaxX += tDeltaX;
        x += stepX;
      } else {
        t = tMaxY;
        tMaxY += tDeltaY;
        y += stepY;
      }
    }
  }
  if (hit && endInside && m_grid.contains(endX, endY)) {
    m_grid.addLogOdds(endX, endY, lOcc, lMin, lMax);
    if (m_options.trackHitMeans) {
      const std::size_t i = m_grid.index(endX, endY);
      const glm::vec2 offset(static_cast<float>(std::clamp(bx - endX, 0.0, 0.999999)),
                             static_cast<float>(std::clamp(by - endY, 0.0, 0.999999)));
      glm::vec3& m = m_hitMean[i];
      if (m.z < static_cast<float>(std::max(1, m_options.hitMeanWindow))) m.z += 1.0f;
      const glm::vec2 mean = glm::vec2(m) + (offset - glm::vec2(m)) / m.z;
      m.x = mean.x;
      m.y = mean.y;
    }
  }
}

}  // namespace bsvr::mapping
