// engine/core: what a mobile capture robot offers to the mapping side — sensor data as plain types
// (LaserScan, RgbdFrame, panoramas) and a drive/odometry interface. The simulated ARC (engine/sim)
// implements it by rendering the building; a real robot driver could implement it too. mapping only
// ever sees this interface, never the renderer.
//
// Frames: the robot base frame is x forward, y left, z up, origin on the floor between the wheels.
// Sensor mounts are Poses of the sensor frame in the base frame. A laser measures in its own xy-plane,
// angles about its +z from its +x. The RGB-D camera frame is OpenCV's (x right, y down, z forward).
// A camera tilt unit (optional, like a Kinect's motor or a servo) turns the RGB-D camera about its own
// x axis (the axis through the optical centre, x right): the camera frame at tilt t is
// tiltedMount(rgbdMount, t), positive t looking up.
// The panorama camera frame is x forward, y left, z up; its equirectangular image has azimuth 0 (its
// +x) at the image centre column, increasing to the left (towards +y), and elevation +90 deg at row 0.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"

namespace bsvr::core {

struct LaserScan {
  double timestamp = 0.0;
  std::string sensor;       // which laser ("front", "rear", ...)
  Pose mount;               // laser frame in the robot base frame
  double angleMin = 0.0;    // radians, first beam
  double angleIncrement = 0.0;
  double rangeMin = 0.05, rangeMax = 30.0;  // metres
  std::vector<float> ranges;  // metres; a value outside [rangeMin, rangeMax] or NaN = no return

  double angle(std::size_t i) const { return angleMin + static_cast<double>(i) * angleIncrement; }
  bool valid(std::size_t i) const { return ranges[i] >= rangeMin && ranges[i] <= rangeMax; }
};

struct RgbdFrame {
  double timestamp = 0.0;
  ImageU8 rgb;    // RGB8
  ImageF depth;   // metres along the optical axis, 0 = no measurement
  std::optional<double> tilt;  // the tilt unit's reading when taken (radians, + up); empty = fixed camera
};

// The RGB-D camera's tilt unit: travel limits and rate (radians, radians/s), and the encoder's step
// (its readings are multiples of it; 0 = exact).
struct CameraTiltUnit {
  bool present = false;
  double min = 0.0, max = 0.0;
  double rate = 0.0;
  double encoderStep = 0.0;
};

// The camera frame of a mount tilted by `tilt` radians about the camera's x axis (+ = up: the optical
// axis, +z, turns towards -y).
inline Pose tiltedMount(const Pose& mount, double tilt) {
  return mount * Pose(glm::angleAxis(tilt, glm::dvec3(1.0, 0.0, 0.0)), glm::dvec3(0.0));
}

struct Panorama {
  double timestamp = 0.0;
  ImageU8 image;  // equirectangular RGB8, width = 2 * height
};

struct PlatformCalibration {
  CameraIntrinsics rgbd;          // colour and depth are registered (one intrinsics)
  Pose rgbdMount;                 // Camera_pos / Camera_rot: RGB-D camera frame in the base frame
  CameraTiltUnit rgbdTilt;        // the camera's tilt unit, when it has one (rgbdMount is at tilt 0)
  Pose panoramaMount;             // 360-degree camera frame in the base frame
  std::vector<LaserScan> lasers;  // geometry only (mount, angles, ranges); `ranges` empty
  double maxSpeed = 0.3;          // m/s
  double maxTurnRate = 1.0;       // rad/s
  double depthUnitsPerMetre = 5000.0;
};

class RobotPlatform {
 public:
  virtual ~RobotPlatform() = default;
  virtual const PlatformCalibration& calibration() const = 0;
  // Seconds since the platform started.
  virtual double time() const = 0;
  // Drives with forward speed v (m/s) and turn rate omega (rad/s) for dt seconds; commands beyond the
  // platform's limits are clamped. Contact with a wall stops the robot (it does not pass through).
  virtual void drive(double v, double omega, double dt) = 0;
  // The wheel odometry's planar pose estimate in its own frame (starts at the identity, drifts).
  virtual Pose odometry() const = 0;
  // One scan per laser, taken now.
  virtual std::vector<LaserScan> scan() = 0;
  virtual Result<RgbdFrame> captureRgbd() = 0;
  // The camera tilt unit (calibration().rgbdTilt): commands a tilt, clamped to its travel; the unit
  // moves towards it at its rate while the platform drives. Without a unit the command is ignored.
  virtual void setCameraTilt(double /*radians*/) {}
  // The tilt unit's encoder reading (0 without a unit).
  virtual double cameraTilt() const { return 0.0; }
  virtual Result<Panorama> capturePanorama() = 0;
  // The true base pose in the map frame, where the platform knows it (a simulator); for evaluation
  // only — mapping algorithms must not use it to decide anything.
  virtual std::optional<Pose> truePose() const { return std::nullopt; }
  // The true tilt of the camera, where the platform knows it; evaluation only, like truePose().
  virtual std::optional<double> trueCameraTilt() const { return std::nullopt; }
};

}  // namespace bsvr::core
