#include "FlyCamera.h"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>

namespace bsvr::app {

FlyCamera::FlyCamera(const render::Camera& start) : m_camera(start) {
  const glm::dvec3 f = glm::normalize(glm::dvec3(start.target - start.eye));
  m_yaw = std::atan2(f.y, f.x);
  m_pitch = std::asin(std::clamp(f.z, -1.0, 1.0));
  m_camera.up = glm::vec3(0, 0, 1);
}

void FlyCamera::update(const FlyInput& in, double dt) {
  const double limit = glm::half_pi<double>() - 0.01;
  m_yaw -= in.mouseDx * m_mouseRadiansPerPixel;
  m_pitch = std::clamp(m_pitch - in.mouseDy * m_mouseRadiansPerPixel, -limit, limit);
  const glm::dvec3 forward(std::cos(m_pitch) * std::cos(m_yaw), std::cos(m_pitch) * std::sin(m_yaw), std::sin(m_pitch));
  const glm::dvec3 right(std::sin(m_yaw), -std::cos(m_yaw), 0.0);
  glm::dvec3 move(0.0);
  if (in.forward) move += forward;
  if (in.back) move -= forward;
  if (in.right) move += right;
  if (in.left) move -= right;
  if (in.up) move.z += 1.0;
  if (in.down) move.z -= 1.0;
  if (glm::length(move) > 0.0) move = glm::normalize(move) * m_speed * (in.fast ? 4.0 : 1.0) * dt;
  const glm::dvec3 eye = glm::dvec3(m_camera.eye) + move;
  m_camera.eye = glm::vec3(eye);
  m_camera.target = glm::vec3(eye + forward);
}

}  // namespace bsvr::app
