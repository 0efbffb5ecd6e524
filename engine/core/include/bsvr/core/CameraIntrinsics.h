// engine/core: pinhole camera with OpenCV's rational distortion model (k1..k6, p1, p2).
// Camera frame is OpenCV's: x right, y down, z forward (optical axis). Pixel (0,0) is the centre of
// the top-left pixel, as in OpenCV.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <optional>

namespace bsvr::core {

struct Distortion {
  // OpenCV order: k1, k2, p1, p2, k3, k4, k5, k6.
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0, k4 = 0, k5 = 0, k6 = 0;
  bool isZero() const;
  std::array<double, 8> toOpenCvOrder() const { return {k1, k2, p1, p2, k3, k4, k5, k6}; }
};

class CameraIntrinsics {
 public:
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  Distortion distortion;

  static CameraIntrinsics pinhole(int width, int height, double fx, double fy, double cx, double cy);
  // Horizontal field of view (radians) for a centred camera without distortion.
  static CameraIntrinsics fromHorizontalFov(int width, int height, double fovXRadians);

  // Normalised undistorted image coordinates (x/z, y/z) -> distorted normalised coordinates.
  glm::dvec2 distortNormalized(const glm::dvec2& xy) const;
  // Inverse of distortNormalized, by Gauss-Newton on the full model; converges to ~1e-12 inside the
  // image for realistic lenses.
  glm::dvec2 undistortNormalized(const glm::dvec2& distorted) const;

  // Camera-frame point -> pixel (with distortion). Empty when the point is not in front (z <= 0).
  std::optional<glm::dvec2> project(const glm::dvec3& pointCamera) const;
  // Pixel + depth along the optical axis (z, metres) -> camera-frame point (distortion removed).
  glm::dvec3 unproject(const glm::dvec2& pixel, double depth) const;
  // Distorted pixel -> the pixel an ideal pinhole camera with the same fx, fy, cx, cy would see.
  glm::dvec2 undistortPixel(const glm::dvec2& pixel) const;

  bool inImage(const glm::dvec2& pixel) const {
    return pixel.x >= -0.5 && pixel.y >= -0.5 && pixel.x < width - 0.5 && pixel.y < height - 0.5;
  }
};

}  // namespace bsvr::core
