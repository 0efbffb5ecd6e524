// engine/sim: every parameter of the simulated ARC robot — limits, noise models, sensor mounts and
// image sizes — with defaults that follow the paper's platform (an iRobot Create base, two 270-degree
// laser scanners, a Kinect, a 360-degree camera on a mast). All randomness comes from `seed`.
#pragma once
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/RobotPlatform.h"

namespace bsvr::sim {

struct StartPose {
  double x = 0.0, y = 0.0, yaw = 0.0;  // building frame, metres / radians
};

// Wheel odometry error. Per sub-step of true travel ds (m) and rotation dtheta (rad) the odometry
// integrates ds' = ds * (1 + scaleError) + N(0, translationSigma^2 * |ds|) and
// dtheta' = dtheta * (1 + turnScaleError) + yawDriftPerMetre * |ds| + N(0, rotationSigma^2 * |dtheta|
// + rotationPerMetreSigma^2 * |ds|): random errors grow like a random walk (sqrt of distance), the
// systematic ones linearly.
struct OdometryNoise {
  double scaleError = 0.02;            // odometry distance = 1.02 x true
  double turnScaleError = 0.01;
  double yawDriftPerMetre = std::numbers::pi / 180.0;  // 1 degree per metre travelled, to the left
  double translationSigma = 0.01;      // m / sqrt(m)
  double rotationSigma = 0.01;         // rad / sqrt(rad)
  double rotationPerMetreSigma = 0.005;  // rad / sqrt(m)
};

struct LaserConfig {
  std::string name = "front";
  core::Pose mount = core::Pose::fromXYYaw(0.15, 0.0, 0.0, 0.25);  // laser frame in the base frame
  double fieldOfView = 1.5 * std::numbers::pi;  // 270 degrees, centred on the laser's +x
  double increment = std::numbers::pi / 720.0;  // 0.25 degrees
  double rangeMin = 0.05, rangeMax = 30.0;
  double sigmaConstant = 0.01;          // range noise sigma = sigmaConstant + sigmaProportional * r
  double sigmaProportional = 0.005;
};

// Kinect-like depth: sigma_z = sigmaCoefficient * z^2 (Khoshelham & Elberink 2012, "Accuracy and
// resolution of Kinect depth data for indoor mapping applications", Sensors 12(2)), quantised to the
// Kinect's disparity steps (1/8 pixel at f = 580 px, baseline 7.5 cm: step = z^2 / (8 f b)), or to
// quantisationStepM when disparity quantisation is off; dropouts where the true depth's 3x3
// neighbourhood spans more than edgeThreshold * depth, outside [minDepth, maxDepth] and at random.
struct DepthNoise {
  double sigmaCoefficient = 1.425e-3;  // 1/m
  bool disparityQuantisation = true;
  double disparityFocal = 580.0;       // px, of the Kinect's IR camera
  double disparityBaseline = 0.075;    // m
  double disparitySubpixels = 8.0;     // disparity steps per pixel
  double quantisationStepM = 0.001;    // used when disparityQuantisation is false (0 = none)
  double edgeThreshold = 0.05;
  double minDepth = 0.5, maxDepth = 4.5;
  double dropoutRate = 0.002;
  double colourSigma = 2.0;            // grey levels, per channel
};

struct SimOptions {
  std::uint64_t seed = 1;
  // Where the robot starts in the building frame; empty = the free grid cell farthest from any
  // obstacle (deterministic).
  std::optional<StartPose> start;
  // Master switch for every random error (odometry, laser, depth, colour); with it off the sensors
  // are exact (depth keeps the range limits and edge dropouts only when `depthArtefactsWithoutNoise`).
  bool noise = true;
  bool depthArtefactsWithoutNoise = false;
  OdometryNoise odometry;
  DepthNoise depth;
  std::vector<LaserConfig> lasers = defaultLasers();

  // Base limits (Create-like) and body.
  double maxSpeed = 0.3;     // m/s
  double maxTurnRate = 1.0;  // rad/s
  double robotRadius = 0.17;  // m
  double subStep = 0.01;     // s, integration step of drive()
  // Heights (m) at which the mesh is sliced for the body's contact test (the laser heights are added).
  std::vector<double> collisionHeights = {0.05, 0.25, 0.6, 1.0};

  // RGB-D camera (colour and depth registered) and its mount (Camera_pos / Camera_rot): OpenCV
  // camera frame in the base frame, default 10 cm forward, 55 cm up, pitched down 10 degrees.
  core::CameraIntrinsics rgbd = core::CameraIntrinsics::pinhole(640, 480, 525.0, 525.0, 319.5, 239.5);
  core::Pose rgbdMount = defaultRgbdMount();
  // The camera's tilt unit (a servo: travel relative to rgbdMount, + up; encoder of 4096 steps per
  // turn, 0.088 degrees). The capture nods the camera with it to see the upper walls.
  core::CameraTiltUnit rgbdTilt = defaultRgbdTilt();
  // 360-degree camera (x forward, y left, z up) on the mast.
  core::Pose panoramaMount = core::Pose::fromXYYaw(0.0, 0.0, 0.0, 1.2);
  int panoramaWidth = 4096;  // height = width / 2
  int cubeFaceSize = 0;      // offscreen render size of one cube face; 0 = panoramaWidth / 4
  double depthUnitsPerMetre = 5000.0;

  static std::vector<LaserConfig> defaultLasers();  // front (+0.15, 0, 0.25) and rear (-0.15, 0, 0.25, yaw pi)
  static core::Pose defaultRgbdMount();
  static core::CameraTiltUnit defaultRgbdTilt();  // -20 .. +45 degrees at 30 degrees/s
};

}  // namespace bsvr::sim
