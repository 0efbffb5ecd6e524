#include "bsvr/render/PinholeProjection.h"

#include "bsvr/core/Assert.h"

namespace bsvr::render {

glm::mat4 projectionFromIntrinsics(const core::CameraIntrinsics& k, float nearPlane, float farPlane) {
  BSVR_ASSERT(k.width > 0 && k.height > 0 && k.fx > 0 && k.fy > 0, "projectionFromIntrinsics(): bad intrinsics");
  BSVR_ASSERT(nearPlane > 0 && farPlane > nearPlane, "projectionFromIntrinsics(): bad near/far");
  // Derived from x_ndc = 2 (u + 0.5) / W - 1 with u = fx X / Z + cx, y_ndc = 1 - 2 (v + 0.5) / H,
  // and the GL eye frame (X, -Y, -Z) of the OpenCV camera frame; clip w = Z. Computed in double.
  const double w = k.width, h = k.height, n = nearPlane, f = farPlane;
  glm::dmat4 p(0.0);  // column-major: p[column][row]
  p[0][0] = 2.0 * k.fx / w;
  p[1][1] = 2.0 * k.fy / h;
  p[2][0] = 1.0 - 2.0 * (k.cx + 0.5) / w;
  p[2][1] = 2.0 * (k.cy + 0.5) / h - 1.0;
  p[2][2] = -(f + n) / (f - n);
  p[2][3] = -1.0;
  p[3][2] = -2.0 * f * n / (f - n);
  return glm::mat4(p);
}

glm::mat4 viewFromCameraPose(const core::Pose& cameraToWorld) {
  // GL eye <- OpenCV camera: flip y and z.
  glm::dmat4 flip(1.0);
  flip[1][1] = -1.0;
  flip[2][2] = -1.0;
  return glm::mat4(flip * cameraToWorld.inverse().toMatrix());
}

double linearDepth(const glm::mat4& projection, double windowDepth) {
  if (windowDepth >= 1.0) return 0.0;
  // ndc z = (A ze + B) / (C ze + D) with the third and fourth rows of the projection; solve for ze.
  const double a = projection[2][2], b = projection[3][2], c = projection[2][3], d = projection[3][3];
  const double ndc = 2.0 * windowDepth - 1.0;
  const double ze = (b - ndc * d) / (ndc * c - a);
  return -ze;
}

}  // namespace bsvr::render
