#include "bsvr/render/Camera.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace bsvr::render {

glm::mat4 Camera::view() const { return glm::lookAt(eye, target, up); }

glm::mat4 Camera::projection(float aspect) const {
  if (orthographic) {
    const float h = orthoHeight * 0.5f;
    const float w = h * aspect;
    return glm::ortho(-w, w, -h, h, nearPlane, farPlane);
  }
  return glm::perspective(glm::radians(fovYDegrees), aspect, nearPlane, farPlane);
}

glm::vec3 Camera::forward() const { return glm::normalize(target - eye); }

bool Camera::worldToPixel(const glm::vec3& world, int width, int height, glm::vec3& pixel) const {
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const glm::vec4 clip = viewProjection(aspect) * glm::vec4(world, 1.0f);
  if (clip.w <= 0.0f) return false;
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  if (ndc.z < -1.0f || ndc.z > 1.0f) return false;
  pixel.x = (ndc.x * 0.5f + 0.5f) * static_cast<float>(width);
  pixel.y = (0.5f - ndc.y * 0.5f) * static_cast<float>(height);  // image rows go down
  pixel.z = ndc.z * 0.5f + 0.5f;
  return true;
}

Camera Camera::lookAtBox(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& viewDirection,
                         float aspect, float fovYDegrees) {
  Camera cam;
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = std::max(0.5f * glm::length(hi - lo), 1e-3f);
  glm::vec3 dir = glm::length(viewDirection) > 0.0f ? glm::normalize(viewDirection) : glm::vec3(0, 1, 0);
  cam.fovYDegrees = fovYDegrees;
  const float halfY = glm::radians(fovYDegrees) * 0.5f;
  const float halfX = std::atan(std::tan(halfY) * aspect);
  const float distance = radius / std::sin(std::min(halfX, halfY));
  cam.target = centre;
  cam.eye = centre - dir * distance;
  cam.up = std::abs(dir.z) > 0.999f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  cam.nearPlane = std::max(distance - radius * 1.05f, distance * 1e-3f);
  cam.farPlane = distance + radius * 1.05f;
  return cam;
}

Camera Camera::topDown(const glm::vec3& lo, const glm::vec3& hi, float aspect) {
  Camera cam;
  const glm::vec3 centre = 0.5f * (lo + hi);
  const glm::vec3 size = glm::max(hi - lo, glm::vec3(1e-3f));
  cam.orthographic = true;
  cam.orthoHeight = std::max(size.y, size.x / aspect) * 1.05f;
  const float lift = std::max(size.z, 1.0f);
  cam.eye = glm::vec3(centre.x, centre.y, hi.z + lift);
  cam.target = glm::vec3(centre.x, centre.y, lo.z);
  cam.up = glm::vec3(0, 1, 0);
  cam.nearPlane = lift * 0.5f;
  cam.farPlane = lift + size.z + lift * 0.5f;
  return cam;
}

}  // namespace bsvr::render
