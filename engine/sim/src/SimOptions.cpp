#include "bsvr/sim/SimOptions.h"

#include <cmath>
#include <numbers>

namespace bsvr::sim {

std::vector<LaserConfig> SimOptions::defaultLasers() {
  LaserConfig front;
  front.name = "front";
  front.mount = core::Pose::fromXYYaw(0.15, 0.0, 0.0, 0.25);
  LaserConfig rear = front;
  rear.name = "rear";
  rear.mount = core::Pose::fromXYYaw(-0.15, 0.0, std::numbers::pi, 0.25);
  return {front, rear};
}

core::Pose SimOptions::defaultRgbdMount() {
  // OpenCV camera frame (x right, y down, z forward) looking along the base's +x, then pitched down:
  // camera z -> base +x, camera x -> base -y, camera y -> base -z.
  const glm::dmat3 level(glm::dvec3(0, -1, 0), glm::dvec3(0, 0, -1), glm::dvec3(1, 0, 0));  // columns
  const double pitch = 10.0 * std::numbers::pi / 180.0;
  // Pitch down: rotate about the camera's x so that its z (forward) gains a +y (down) component.
  const double c = std::cos(pitch), s = std::sin(pitch);
  const glm::dmat3 tilt(glm::dvec3(1, 0, 0), glm::dvec3(0, c, -s), glm::dvec3(0, s, c));  // columns
  glm::dmat4 m(level * tilt);
  m[3] = glm::dvec4(0.10, 0.0, 0.55, 1.0);
  return core::Pose::fromMatrix(m);
}

core::CameraTiltUnit SimOptions::defaultRgbdTilt() {
  constexpr double deg = std::numbers::pi / 180.0;
  core::CameraTiltUnit t;
  t.present = true;
  t.min = -20.0 * deg;
  t.max = 45.0 * deg;
  t.rate = 30.0 * deg;
  t.encoderStep = 2.0 * std::numbers::pi / 4096.0;
  return t;
}

}  // namespace bsvr::sim
