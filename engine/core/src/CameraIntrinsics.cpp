#include "bsvr/core/CameraIntrinsics.h"

#include <glm/mat2x2.hpp>

#include <cmath>

namespace bsvr::core {

bool Distortion::isZero() const {
  return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0 && k4 == 0 && k5 == 0 && k6 == 0;
}

CameraIntrinsics CameraIntrinsics::pinhole(int width, int height, double fx, double fy, double cx, double cy) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = fx;
  k.fy = fy;
  k.cx = cx;
  k.cy = cy;
  return k;
}

CameraIntrinsics CameraIntrinsics::fromHorizontalFov(int width, int height, double fovX) {
  const double f = 0.5 * width / std::tan(0.5 * fovX);
  return pinhole(width, height, f, f, 0.5 * (width - 1), 0.5 * (height - 1));
}

glm::dvec2 CameraIntrinsics::distortNormalized(const glm::dvec2& p) const {
  const Distortion& d = distortion;
  const double x = p.x, y = p.y;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = (1 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6) / (1 + d.k4 * r2 + d.k5 * r4 + d.k6 * r6);
  return {x * radial + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
          y * radial + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y};
}

glm::dvec2 CameraIntrinsics::undistortNormalized(const glm::dvec2& target) const {
  if (distortion.isZero()) return target;
  // Gauss-Newton with a numeric Jacobian: robust for the rational model, where OpenCV's fixed-point
  // iteration can stall near the image corners.
  glm::dvec2 x = target;
  for (int it = 0; it < 50; ++it) {
    const glm::dvec2 f = distortNormalized(x) - target;
    if (glm::dot(f, f) < 1e-26) break;
    const double h = 1e-7;
    const glm::dvec2 dx = (distortNormalized(x + glm::dvec2(h, 0)) - distortNormalized(x - glm::dvec2(h, 0))) / (2 * h);
    const glm::dvec2 dy = (distortNormalized(x + glm::dvec2(0, h)) - distortNormalized(x - glm::dvec2(0, h))) / (2 * h);
    const glm::dmat2 j(dx, dy);
    const double det = glm::determinant(j);
    if (std::abs(det) < 1e-15) break;
    x -= glm::inverse(j) * f;
  }
  return x;
}

std::optional<glm::dvec2> CameraIntrinsics::project(const glm::dvec3& pc) const {
  if (!(pc.z > 0.0)) return std::nullopt;
  const glm::dvec2 d = distortNormalized({pc.x / pc.z, pc.y / pc.z});
  return glm::dvec2(fx * d.x + cx, fy * d.y + cy);
}

glm::dvec3 CameraIntrinsics::unproject(const glm::dvec2& pixel, double depth) const {
  const glm::dvec2 n = undistortNormalized({(pixel.x - cx) / fx, (pixel.y - cy) / fy});
  return {n.x * depth, n.y * depth, depth};
}

glm::dvec2 CameraIntrinsics::undistortPixel(const glm::dvec2& pixel) const {
  const glm::dvec2 n = undistortNormalized({(pixel.x - cx) / fx, (pixel.y - cy) / fy});
  return {fx * n.x + cx, fy * n.y + cy};
}

}  // namespace bsvr::core
