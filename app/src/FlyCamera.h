// app: a first-person fly camera for `bsvr view` — yaw/pitch from the mouse, WASD in the view plane,
// Q/E down/up along world z. Pure math over render::Camera, so it is testable without a window.
#pragma once
#include <glm/vec3.hpp>

#include "bsvr/render/Camera.h"

namespace bsvr::app {

struct FlyInput {
  bool forward = false, back = false, left = false, right = false, down = false, up = false, fast = false;
  double mouseDx = 0.0, mouseDy = 0.0;  // pixels moved while looking
};

class FlyCamera {
 public:
  explicit FlyCamera(const render::Camera& start);
  void update(const FlyInput& input, double dt);
  const render::Camera& camera() const { return m_camera; }
  void setSpeed(double metresPerSecond) { m_speed = metresPerSecond; }
  double yaw() const { return m_yaw; }
  double pitch() const { return m_pitch; }

 private:
  render::Camera m_camera;
  double m_yaw = 0.0;    // radians, from +x towards +y
  double m_pitch = 0.0;  // radians, positive looks up
  double m_speed = 2.0;  // metres per second
  double m_mouseRadiansPerPixel = 0.003;
};

}  // namespace bsvr::app
