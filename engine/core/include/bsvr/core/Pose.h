// engine/core: rigid transforms. A Pose maps points from its own (child) frame to its parent frame:
// p_parent = rotation * p_child + translation. Double precision, because building-scale maps are
// tens of metres across and mapping composes thousands of poses.
#pragma once
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace bsvr::core {

class Pose {
 public:
  Pose() = default;
  Pose(const glm::dquat& rotation, const glm::dvec3& translation);

  static Pose identity() { return {}; }
  // Rotation about +z (yaw, radians) then translation: the usual planar robot pose.
  static Pose fromXYYaw(double x, double y, double yaw, double z = 0.0);
  // From a 4x4 rigid matrix; the rotation block is re-orthonormalised.
  static Pose fromMatrix(const glm::dmat4& m);
  static Pose fromEulerZYX(double yaw, double pitch, double roll, const glm::dvec3& translation);
  // Spherical-linear rotation and linear translation; s = 0 gives a, s = 1 gives b.
  static Pose interpolate(const Pose& a, const Pose& b, double s);

  const glm::dquat& rotation() const { return m_rotation; }
  const glm::dvec3& translation() const { return m_translation; }
  void setRotation(const glm::dquat& q);
  void setTranslation(const glm::dvec3& t) { m_translation = t; }

  // (a * b).apply(p) == a.apply(b.apply(p)).
  Pose operator*(const Pose& other) const;
  Pose inverse() const;
  glm::dvec3 apply(const glm::dvec3& p) const { return m_rotation * p + m_translation; }
  glm::dvec3 rotate(const glm::dvec3& v) const { return m_rotation * v; }
  glm::dmat4 toMatrix() const;
  double yaw() const;  // heading of the rotated +x axis in the xy-plane, radians

  // Distance in translation (metres) and rotation angle (radians) between two poses.
  static double translationDistance(const Pose& a, const Pose& b);
  static double rotationAngle(const Pose& a, const Pose& b);

 private:
  glm::dquat m_rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 m_translation{0.0};
};

}  // namespace bsvr::core
