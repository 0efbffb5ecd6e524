// mapping/rgbd: one RGB-D frame prepared for superimposition, in the camera's optical frame (x right,
// y down, z forward, metres): per-pixel 3D points from depth (undistorted with the intrinsics'
// model), per-pixel normals, and a mask of usable pixels — valid depth within range and not at a
// depth boundary (the paper drops boundary pixels: their depth mixes foreground and background).
#pragma once
#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"

namespace bsvr::mapping {

struct DepthFrameOptions {
  double minDepth = 0.3, maxDepth = 6.0;  // metres; outside = no depth
  // A pixel is a depth boundary when a neighbour within boundaryRadius pixels differs in depth by
  // more than boundaryJump * depth (relative, so far walls are not all boundary) or has no depth.
  double boundaryJump = 0.04;
  int boundaryRadius = 2;
  int normalRadius = 3;  // pixels; normals from the neighbours' points (central differences or a fit)
  // Rows on OpenCV's thread pool; false = this thread only (a mapper that already runs one frame per
  // core gains nothing from it).
  bool parallel = true;
};

struct DepthFrame {
  int width = 0, height = 0;
  std::vector<glm::vec3> points;     // row-major per pixel; NaN where there is no depth
  // Unit, facing the camera; NaN where unknown (no depth, a boundary, or no neighbour on the same
  // surface). From central differences at normalRadius; a neighbour across a depth step (more than
  // boundaryJump * depth * normalRadius / boundaryRadius away) is replaced by the pixel itself.
  std::vector<glm::vec3> normals;
  std::vector<std::uint8_t> usable;  // 1 = depth valid, in range, not a boundary, normal known
  std::size_t usableCount = 0;
  std::size_t index(int x, int y) const { return static_cast<std::size_t>(y) * width + x; }
};

// The per-pixel ray table is built once per intrinsics (cached, thread-safe). Asserts that the depth image has the intrinsics' size.
DepthFrame prepareDepthFrame(const core::ImageF& depthMetres, const core::CameraIntrinsics& intrinsics,
                             const DepthFrameOptions& options = {});
// The same into `out`, reusing its buffers: a mapper that keeps one DepthFrame per worker avoids
// reallocating (and page-faulting) ~8 MB per VGA frame.
void prepareDepthFrame(const core::ImageF& depthMetres, const core::CameraIntrinsics& intrinsics,
                       const DepthFrameOptions& options, DepthFrame& out);

}  // namespace bsvr::mapping
