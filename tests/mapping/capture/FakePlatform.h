// A core::RobotPlatform over a hand-made occupancy grid, for testing the capture session without a
// renderer: exact unicycle motion with drifting odometry, lasers ray-cast on the grid (with noise),
// and flat synthetic RGB-D / panorama images. Deterministic for a seed.
#pragma once
#include <glm/gtc/constants.hpp>

#include <cmath>
#include <random>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::test {

class FakePlatform final : public core::RobotPlatform {
 public:
  FakePlatform(core::OccupancyGrid truth, core::Pose start, std::uint64_t seed = 1)
      : m_truth(std::move(truth)), m_pose(start), m_rng(seed) {
    m_cal.rgbd = core::CameraIntrinsics::pinhole(64, 48, 52.5, 52.5, 31.5, 23.5);
    m_cal.rgbdMount = core::Pose::fromEulerZYX(-glm::half_pi<double>(), 0.0, -glm::half_pi<double>(), {0.1, 0, 0.5});
    m_cal.panoramaMount = core::Pose::fromXYYaw(0, 0, 0, 1.2);
    core::LaserScan front;
    front.sensor = "front";
    front.mount = core::Pose::fromXYYaw(0.15, 0.0, 0.0, 0.25);
    front.angleMin = -0.75 * glm::pi<double>();
    front.angleIncrement = glm::radians(0.5);
    front.rangeMax = 30.0;
    front.ranges.assign(541, 0.0f);
    core::LaserScan rear = front;
    rear.sensor = "rear";
    rear.mount = core::Pose::fromXYYaw(-0.15, 0.0, glm::pi<double>(), 0.25);
    m_cal.lasers = {front, rear};
  }

  const core::PlatformCalibration& calibration() const override { return m_cal; }
  double time() const override { return m_time; }
  void drive(double v, double omega, double dt) override {
    v = std::clamp(v, -m_cal.maxSpeed, m_cal.maxSpeed);
    omega = std::clamp(omega, -m_cal.maxTurnRate, m_cal.maxTurnRate);
    const double ds = v * dt, dth = omega * dt;
    const core::Pose step = core::Pose::fromXYYaw(ds, 0.0, dth);
    const core::Pose next = m_pose * step;
    int x, y;
    if (m_truth.worldToCell({next.translation().x, next.translation().y}, x, y) &&
        m_truth.state(x, y) == core::CellState::Free)
      m_pose = next;
    // Odometry: 2 % long, 1 degree per metre to the left.
    m_odom = m_odom * core::Pose::fromXYYaw(ds * 1.02, 0.0, dth + glm::radians(1.0) * std::abs(ds));
    m_time += dt;
    if (m_cal.rgbdTilt.present) {
      const double step = m_cal.rgbdTilt.rate * dt;
      m_tilt += std::clamp(m_tiltCommand - m_tilt, -step, step);
    }
  }
  // An exact tilt unit (-10..+50 degrees at 20 degrees/s, reading 0.01 degree off), off by default.
  void addTiltUnit() { m_cal.rgbdTilt = {true, glm::radians(-10.0), glm::radians(50.0), glm::radians(20.0), 0.0}; }
  void setCameraTilt(double t) override {
    if (m_cal.rgbdTilt.present) m_tiltCommand = std::clamp(t, m_cal.rgbdTilt.min, m_cal.rgbdTilt.max);
  }
  double cameraTilt() const override { return m_cal.rgbdTilt.present ? m_tilt + glm::radians(0.01) : 0.0; }
  std::optional<double> trueCameraTilt() const override {
    return m_cal.rgbdTilt.present ? std::optional<double>(m_tilt) : std::nullopt;
  }
  core::Pose odometry() const override { return m_odom; }
  std::vector<core::LaserScan> scan() override {
    std::vector<core::LaserScan> out = m_cal.lasers;
    std::normal_distribution<double> noise(0.0, 1.0);
    for (core::LaserScan& s : out) {
      s.timestamp = m_time;
      const core::Pose laser = m_pose * s.mount;
      for (std::size_t i = 0; i < s.ranges.size(); ++i) {
        const double a = laser.yaw() + s.angle(i);
        const auto hit = core::castRay(m_truth, {laser.translation().x, laser.translation().y},
                                       {std::cos(a), std::sin(a)}, s.rangeMax);
        if (!hit.hit) {
          s.ranges[i] = std::numeric_limits<float>::quiet_NaN();
          continue;
        }
        // The walls are infinitely thin at the wall cells' centre lines: continue from where the ray
        // entered the cell to the cell's centre line (the face it crossed tells which).
        const glm::dvec2 o(laser.translation().x, laser.translation().y), dir(std::cos(a), std::sin(a));
        const glm::dvec2 entry = o + dir * hit.distance;
        const glm::dvec2 c = m_truth.cellCentre(hit.x, hit.y);
        const double half = 0.5 * m_truth.resolution();
        const bool xFace = std::abs(std::abs(entry.x - c.x) - half) < std::abs(std::abs(entry.y - c.y) - half);
        const double extra = xFace ? std::abs(c.x - entry.x) / std::max(1e-9, std::abs(dir.x))
                                   : std::abs(c.y - entry.y) / std::max(1e-9, std::abs(dir.y));
        const double r = hit.distance + std::min(extra, m_truth.resolution());
        s.ranges[i] = static_cast<float>(r + (0.01 + 0.005 * r) * noise(m_rng));
      }
    }
    return out;
  }
  core::Result<core::RgbdFrame> captureRgbd() override {
    core::RgbdFrame f;
    f.timestamp = m_time;
    f.rgb = core::ImageU8(64, 48, 3, static_cast<std::uint8_t>(m_frames++ % 200));
    f.depth = core::ImageF(64, 48, 1, 2.0f);
    if (m_cal.rgbdTilt.present) f.tilt = cameraTilt();
    return f;
  }
  core::Result<core::Panorama> capturePanorama() override {
    core::Panorama p;
    p.timestamp = m_time;
    p.image = core::ImageU8(32, 16, 3, 128);
    return p;
  }
  std::optional<core::Pose> truePose() const override { return m_pose; }

 private:
  core::OccupancyGrid m_truth;
  core::Pose m_pose, m_odom;
  double m_time = 0.0;
  int m_frames = 0;
  core::PlatformCalibration m_cal;
  double m_tilt = 0.0, m_tiltCommand = 0.0;
  std::mt19937_64 m_rng;
};

// Two rooms (6 x 4 m and 4 x 4 m) joined by a 1 m door, walls one cell thick, outside unknown.
inline core::OccupancyGrid twoRooms(double res = 0.05) {
  const int w = static_cast<int>(11.0 / res), h = static_cast<int>(5.0 / res);
  core::OccupancyGrid g(w, h, res, core::Pose::fromXYYaw(-0.5, -0.5, 0.0));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 c = g.cellCentre(x, y);
      const bool inside = c.x > -0.05 && c.x < 10.05 && c.y > -0.05 && c.y < 4.05;
      const bool wall = inside && (c.x < 0.05 || c.x > 9.95 || c.y < 0.05 || c.y > 3.95 ||
                                   (std::abs(c.x - 6.0) < 0.05 && !(c.y > 1.5 && c.y < 2.5)));
      g.setProbability(x, y, !inside ? 0.5 : wall ? 0.95 : 0.05);
    }
  return g;
}

}  // namespace bsvr::test
