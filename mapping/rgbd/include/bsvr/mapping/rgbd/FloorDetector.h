// mapping/rgbd: the floor in one RGB-D frame (the paper, IV.D): RANSAC on `samples` points drawn
// from the frame's usable points, `iterations` hypotheses, each the plane a x + b y + c z - 1 = 0
// through three points, rejected unless its normal is within maxTilt of the expected up direction;
// a hypothesis scores its inliers within `inlierDistance`; the best is refit (least squares) on its
// inliers. From the plane: the camera's height above the floor and the rotation that maps floor
// points onto a horizontal plane, i.e. the z, pitch and roll that the robot-mode superimposition
// keeps fixed. Deterministic for a seed.
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <optional>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"

namespace bsvr::mapping {

struct FloorDetectorOptions {
  int samples = 1000;
  int iterations = 1000;
  double inlierDistance = 0.02;  // metres
  double maxTiltDegrees = 15.0;  // between the plane's normal and expectedUp
  glm::dvec3 expectedUp{0.0, -1.0, 0.0};  // in the camera frame: the prior from the mount (y down)
  double minInlierShare = 0.1;   // of the samples; below it there is no floor in view
  int minInliers = 50;
  // The least-squares refit leaves out inliers whose pixel normal is further than this from the
  // plane's (the foot of a wall lies within inlierDistance of the floor); 0 = refit on all inliers.
  double refitMaxNormalAngleDegrees = 30.0;
  // > 0: the camera's expected height above the floor (e.g. the mount's z); hypotheses whose height
  // differs by more than maxHeightDifference are rejected like tilted ones. Without it the largest
  // horizontal plane wins, which for a hand-held camera is often a table top.
  double expectedHeight = 0.0;
  double maxHeightDifference = 0.15;
  std::uint64_t seed = 1;
};

struct FloorPlane {
  glm::dvec3 normal{0.0};  // unit, pointing up (away from the floor, towards the camera)
  double distance = 0.0;   // camera height above the plane, metres (camera is at +distance along normal)
  int inliers = 0, samples = 0;
  double rmsDistance = 0.0;  // metres, of the inliers to the refit plane
  // The rotation (about the camera centre) that turns `normal` into the world up (0, 0, 1) while
  // keeping the camera's viewing direction's heading: with it, points p_floor -> R p + (0,0,h)
  // lie on z = 0 (R and T of the paper). pitch/roll below are read from it.
  core::Pose cameraToLevel;  // maps camera-frame points to a frame with z up and the floor at z = 0
  // Radians, of the camera's z-up frame against level: the camera body (x = optical axis, y = left,
  // z = up) in the level frame is Pose::fromEulerZYX(0, pitch, roll): pitch > 0 looks down, roll > 0
  // lowers the image's right side. The level frame's x is the optical axis projected on the floor
  // (the image's up direction when the camera looks straight down), so yaw is 0 by construction.
  double pitch = 0.0, roll = 0.0;
};

// The RANSAC scores hypotheses on the samples exactly as the paper; the refit (two rounds of total
// least squares on the inliers) leaves out points whose normal disagrees (refitMaxNormalAngleDegrees).
// Fails (message says why: too few usable points, no horizontal plane, too few inliers) when the
// frame shows no floor; such frames are left out of the robot-mode (3-DOF) superimposition.
core::Result<FloorPlane> detectFloor(const DepthFrame& frame, const FloorDetectorOptions& options = {});

}  // namespace bsvr::mapping
