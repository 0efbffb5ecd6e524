#include "ScanSimulator.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bsvr::test {

core::OccupancyGrid rasterise(const std::vector<WallRect>& walls, glm::dvec2 lo, glm::dvec2 hi, double resolution,
                              const WallRect* interior) {
  const int w = static_cast<int>(std::ceil((hi.x - lo.x) / resolution - 1e-9));
  const int h = static_cast<int>(std::ceil((hi.y - lo.y) / resolution - 1e-9));
  core::OccupancyGrid g(w, h, resolution, core::Pose::fromXYYaw(lo.x, lo.y, 0.0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 c = g.cellCentre(x, y);
      const bool inside = !interior || (c.x >= interior->min.x && c.y >= interior->min.y && c.x <= interior->max.x &&
                                        c.y <= interior->max.y);
      if (inside) g.setProbability(x, y, 0.02);
    }
  for (const WallRect& r : walls) {
    // Cells overlapping the rectangle (open overlap, so a rectangle ending on a cell edge stops there).
    const int x0 = std::max(0, static_cast<int>(std::floor((r.min.x - lo.x) / resolution + 1e-9)));
    const int x1 = std::min(w - 1, static_cast<int>(std::ceil((r.max.x - lo.x) / resolution - 1e-9)) - 1);
    const int y0 = std::max(0, static_cast<int>(std::floor((r.min.y - lo.y) / resolution + 1e-9)));
    const int y1 = std::min(h - 1, static_cast<int>(std::ceil((r.max.y - lo.y) / resolution - 1e-9)) - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) g.setProbability(x, y, 0.98);
  }
  return g;
}

ScanSimulator::ScanSimulator(const core::OccupancyGrid& truth, const LaserSimOptions& options, unsigned long long seed)
    : m_truth(truth), m_options(options), m_rng(seed) {}

std::vector<core::LaserScan> ScanSimulator::scan(const core::Pose& truePose, double timestamp) {
  m_trueBeams.clear();
  std::vector<core::LaserScan> out;
  out.push_back(scanOne(truePose, core::Pose::fromXYYaw(0.15, 0.0, 0.0, 0.2), "front", timestamp));
  out.push_back(scanOne(truePose, core::Pose::fromXYYaw(-0.15, 0.0, std::numbers::pi, 0.2), "rear", timestamp));
  return out;
}

core::LaserScan ScanSimulator::scanOne(const core::Pose& truePose, const core::Pose& mount, const char* name,
                                       double timestamp) {
  core::LaserScan s;
  s.timestamp = timestamp;
  s.sensor = name;
  s.mount = mount;
  const double inc = m_options.incrementDeg * std::numbers::pi / 180.0;
  const int n = static_cast<int>(std::lround(m_options.fovDeg / m_options.incrementDeg)) + 1;
  s.angleMin = -0.5 * (n - 1) * inc;
  s.angleIncrement = inc;
  s.rangeMin = 0.05;
  s.rangeMax = m_options.rangeMax;
  s.ranges.resize(n);
  const core::Pose sensor = truePose * mount;
  const glm::dvec2 o(sensor.translation().x, sensor.translation().y);
  const double yaw = sensor.yaw();
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    const double a = yaw + s.angle(i);
    const glm::dvec2 d(std::cos(a), std::sin(a));
    const core::GridRayHit hit = core::castRay(m_truth, o, d, m_options.rangeMax);
    if (!hit.hit) {
      s.ranges[i] = std::numeric_limits<float>::infinity();
      continue;
    }
    m_trueBeams.push_back({o, o + d * hit.distance});
    const double sigma = m_options.noiseConst + m_options.noiseRel * hit.distance;
    s.ranges[i] = static_cast<float>(hit.distance + sigma * n01(m_rng));
  }
  return s;
}

std::vector<core::Pose> followWaypoints(const core::Pose& start, const std::vector<glm::dvec2>& waypoints, double dt,
                                        double vMax, double wMax) {
  std::vector<core::Pose> poses{start};
  double x = start.translation().x, y = start.translation().y, th = start.yaw();
  for (const glm::dvec2& wp : waypoints) {
    for (int guard = 0; guard < 100000; ++guard) {
      const double dx = wp.x - x, dy = wp.y - y;
      if (std::hypot(dx, dy) < 0.05) break;
      const double err = std::remainder(std::atan2(dy, dx) - th, 2.0 * std::numbers::pi);
      const double w = std::clamp(2.0 * err, -wMax, wMax);
      const double c = std::max(0.0, std::cos(err));
      const double v = std::min(vMax * c * c * c * c, std::hypot(dx, dy) / dt);
      // Exact unicycle integration over dt.
      if (std::abs(w) > 1e-9) {
        x += v / w * (std::sin(th + w * dt) - std::sin(th));
        y -= v / w * (std::cos(th + w * dt) - std::cos(th));
      } else {
        x += v * dt * std::cos(th);
        y += v * dt * std::sin(th);
      }
      th += w * dt;
      poses.push_back(core::Pose::fromXYYaw(x, y, th));
    }
  }
  return poses;
}

std::vector<core::Pose> driftingOdometry(const std::vector<core::Pose>& truePoses, double scaleError,
                                         double yawDriftPerMetre, unsigned long long seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<core::Pose> odom{core::Pose::identity()};
  for (std::size_t i = 1; i < truePoses.size(); ++i) {
    const core::Pose rel = truePoses[i - 1].inverse() * truePoses[i];
    const double dx = rel.translation().x, dy = rel.translation().y, dth = rel.yaw();
    const double dist = std::hypot(dx, dy);
    const double s = 1.0 + scaleError;
    const double dthOdom = dth + yawDriftPerMetre * dist + 0.002 * std::abs(dth) * n01(rng);
    const core::Pose relOdom = core::Pose::fromXYYaw(dx * s + 0.001 * dist * n01(rng), dy * s, dthOdom);
    odom.push_back(odom.back() * relOdom);
  }
  return odom;
}

}  // namespace bsvr::test
