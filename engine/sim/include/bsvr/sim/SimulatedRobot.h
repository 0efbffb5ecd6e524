// engine/sim: the simulated ARC ("automatic room capturer") in a generated building: a differential-
// drive base that cannot pass through walls, wheel odometry that drifts, two laser scanners ray-cast
// exactly against the truth mesh, a Kinect-like RGB-D camera and a 360-degree camera rendered
// offscreen through engine/render. It implements core::RobotPlatform, so the mapping side drives it
// exactly as it would drive a real robot; truePose() is there for evaluation only.
//
// Building folder: the output of `bsvr building generate` (truth.glb; model frame = building frame,
// z up, metres; grid.yaml + grid.pgm, used to choose a default start). Not thread-safe; the robot owns
// an OSMesa context (made on the first capture, so laser-only use never needs GL) and must be used
// from the thread that created it.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <random>

#include "bsvr/core/RobotPlatform.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/sim/SegmentMap.h"
#include "bsvr/sim/SimOptions.h"

namespace bsvr::sim {

class SimulatedRobot final : public core::RobotPlatform {
 public:
  // Fails when the folder lacks truth.glb / grid.yaml, the options are out of range (sizes, limits),
  // the start pose is inside or touching a wall, or no offscreen GL 4.5 context can be made.
  static core::Result<std::unique_ptr<SimulatedRobot>> create(const SimOptions& options,
                                                              const std::filesystem::path& buildingDir);
  ~SimulatedRobot() override;

  const core::PlatformCalibration& calibration() const override { return m_calibration; }
  double time() const override { return m_time; }
  void drive(double v, double omega, double dt) override;
  core::Pose odometry() const override { return m_odometry; }
  std::vector<core::LaserScan> scan() override;
  core::Result<core::RgbdFrame> captureRgbd() override;
  core::Result<core::Panorama> capturePanorama() override;
  std::optional<core::Pose> truePose() const override { return m_truePose; }
  void setCameraTilt(double radians) override;
  double cameraTilt() const override;
  std::optional<double> trueCameraTilt() const override {
    return m_calibration.rgbdTilt.present ? std::optional<double>(m_tilt) : std::nullopt;
  }

  // --- simulator extras (not part of the platform) ---
  // True when the last drive() was stopped by contact with a wall (a bumper).
  bool bumped() const { return m_bumped; }
  // Teleports the robot (truth only; odometry is not touched). Fails when the pose touches a wall.
  core::Status setTruePose(double x, double y, double yaw);
  // True camera poses in the building frame: truePose * mount.
  core::Pose trueRgbdPose() const { return m_truePose * core::tiltedMount(m_calibration.rgbdMount, m_tilt); }
  core::Pose truePanoramaPose() const { return m_truePose * m_calibration.panoramaMount; }
  // The exact laser-height slice of the building (for tests and debugging views).
  const SegmentMap& laserGeometry(std::size_t laser = 0) const;
  const core::OccupancyGrid& truthGrid() const { return m_grid; }
  const SimOptions& options() const { return m_options; }

  struct Graphics;  // offscreen context + renderer, private

 private:
  SimulatedRobot() = default;
  bool collides(const glm::dvec2& p) const;
  core::Status ensureGraphics();  // the offscreen context is made on the first capture
  core::Status renderView(const core::CameraIntrinsics& k, const core::Pose& cameraToWorld, double nearPlane,
                          double farPlane);

  SimOptions m_options;
  core::PlatformCalibration m_calibration;
  core::OccupancyGrid m_grid;
  core::Model m_model;                  // truth.glb, uploaded on the first capture
  std::vector<SegmentMap> m_laserMaps;  // one per laser
  SegmentMap m_collision;               // union of the collision slices
  core::Pose m_truePose;
  core::Pose m_odometry;
  double m_time = 0.0;
  double m_tilt = 0.0, m_tiltCommand = 0.0;  // radians, the tilt unit's true angle and its command
  bool m_bumped = false;
  std::mt19937_64 m_odometryRng, m_laserRng, m_depthRng;
  std::unique_ptr<Graphics> m_graphics;
};

}  // namespace bsvr::sim
