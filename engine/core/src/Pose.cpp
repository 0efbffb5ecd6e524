#include "bsvr/core/Pose.h"

#include <glm/gtc/matrix_access.hpp>
#include <glm/gtx/quaternion.hpp>

#include <cmath>
#include <limits>

#include "bsvr/core/Assert.h"

namespace bsvr::core {

Pose::Pose(const glm::dquat& rotation, const glm::dvec3& translation) : m_translation(translation) {
  setRotation(rotation);
}

void Pose::setRotation(const glm::dquat& q) {
  const double n = glm::length(q);
  BSVR_ASSERT(std::isfinite(n) && n > 1e-12, "Pose::setRotation(): zero or non-finite quaternion");
  // Normalising is made idempotent: a quaternion already of unit length to rounding keeps its bits,
  // so a pose written with full precision and read back is the same pose (checkpoints, resume).
  m_rotation = std::abs(n - 1.0) <= 4.0 * std::numeric_limits<double>::epsilon() ? q : q / n;
}

Pose Pose::fromXYYaw(double x, double y, double yaw, double z) {
  return {glm::angleAxis(yaw, glm::dvec3(0, 0, 1)), glm::dvec3(x, y, z)};
}

Pose Pose::fromEulerZYX(double yaw, double pitch, double roll, const glm::dvec3& translation) {
  const glm::dquat q = glm::angleAxis(yaw, glm::dvec3(0, 0, 1)) * glm::angleAxis(pitch, glm::dvec3(0, 1, 0)) *
                       glm::angleAxis(roll, glm::dvec3(1, 0, 0));
  return {q, translation};
}

Pose Pose::fromMatrix(const glm::dmat4& m) {
  glm::dmat3 r(m);
  // Gram-Schmidt on the columns keeps a slightly non-orthonormal input (float round trips) rigid.
  glm::dvec3 c0 = glm::normalize(r[0]);
  glm::dvec3 c1 = glm::normalize(r[1] - glm::dot(r[1], c0) * c0);
  glm::dvec3 c2 = glm::cross(c0, c1);
  const glm::dmat3 ortho(c0, c1, c2);
  return {glm::quat_cast(ortho), glm::dvec3(m[3])};
}

Pose Pose::interpolate(const Pose& a, const Pose& b, double s) {
  glm::dquat qb = b.m_rotation;
  if (glm::dot(a.m_rotation, qb) < 0.0) qb = -qb;  // shortest arc
  return {glm::slerp(a.m_rotation, qb, s), glm::mix(a.m_translation, b.m_translation, s)};
}

Pose Pose::operator*(const Pose& other) const {
  return {m_rotation * other.m_rotation, m_rotation * other.m_translation + m_translation};
}

Pose Pose::inverse() const {
  const glm::dquat qi = glm::conjugate(m_rotation);
  return {qi, -(qi * m_translation)};
}

glm::dmat4 Pose::toMatrix() const {
  glm::dmat4 m = glm::mat4_cast(m_rotation);
  m[3] = glm::dvec4(m_translation, 1.0);
  return m;
}

double Pose::yaw() const {
  const glm::dvec3 x = m_rotation * glm::dvec3(1, 0, 0);
  return std::atan2(x.y, x.x);
}

double Pose::translationDistance(const Pose& a, const Pose& b) {
  return glm::length(a.m_translation - b.m_translation);
}

double Pose::rotationAngle(const Pose& a, const Pose& b) {
  const glm::dquat d = glm::conjugate(a.m_rotation) * b.m_rotation;
  const double w = std::min(1.0, std::abs(d.w));
  return 2.0 * std::acos(w);
}

}  // namespace bsvr::core
