// engine/render: GL matrices for cameras described the way computer vision describes them — a
// core::CameraIntrinsics (OpenCV pixel convention, principal point anywhere) and a core::Pose of the
// OpenCV camera frame (x right, y down, z forward) in the world. Rendering with these puts a world
// point exactly at the pixel CameraIntrinsics::project() predicts, so simulated sensors (RGB-D, cube
// faces of a panorama) and the geometry code that consumes their images agree to a fraction of a pixel.
// Distortion is ignored (GL rasterises an ideal pinhole).
#pragma once
#include <glm/mat4x4.hpp>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Pose.h"

namespace bsvr::render {

// OpenGL projection (clip z in [-w, w]) for a width x height viewport: pixel (u, v) of OpenCV (centre
// of the top-left pixel = (0, 0)) maps to the GL window position (u + 0.5, height - v - 0.5).
glm::mat4 projectionFromIntrinsics(const core::CameraIntrinsics& intrinsics, float nearPlane, float farPlane);

// World -> GL eye matrix for an OpenCV camera whose frame-to-world pose is `cameraToWorld`
// (GL eye x = camera x, GL eye y = -camera y, GL eye -z = camera z).
glm::mat4 viewFromCameraPose(const core::Pose& cameraToWorld);

// Linear depth along the optical axis (metres, > 0) from a window depth value in [0, 1] rendered with
// `projection` (perspective or orthographic). Returns 0 for window depth 1 (the cleared far plane).
double linearDepth(const glm::mat4& projection, double windowDepth);

}  // namespace bsvr::render
