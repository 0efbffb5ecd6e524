// engine/render: a camera as plain data (eye, target, up, lens), and the matrices the renderer draws
// with. The project's world is z-up and in metres, so `up` defaults to +z. Projections follow the
// OpenGL convention (clip z in [-w, w]); pixel helpers use image coordinates (top row first, pixel
// centres at +0.5) so that tests and tools can say where a world point lands in a readPixels() image.
#pragma once
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace bsvr::render {

struct Camera {
  glm::vec3 eye{4.0f, -6.0f, 3.0f};
  glm::vec3 target{0.0f};
  glm::vec3 up{0.0f, 0.0f, 1.0f};
  float fovYDegrees = 60.0f;  // perspective only
  float nearPlane = 0.05f;
  float farPlane = 1000.0f;
  bool orthographic = false;
  float orthoHeight = 10.0f;  // world height (metres) seen by an orthographic camera

  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;  // aspect = width / height
  glm::mat4 viewProjection(float aspect) const { return projection(aspect) * view(); }
  glm::vec3 forward() const;  // unit vector from eye to target

  // Where a world point lands in a width x height image: x, y in pixels (top row first, the
  // centre of pixel (i, j) is (i + 0.5, j + 0.5)), z = window depth in [0, 1]. Returns false when the
  // point is behind the eye or outside the near/far range.
  bool worldToPixel(const glm::vec3& world, int width, int height, glm::vec3& pixel) const;

  // A perspective camera looking along `viewDirection` (eye -> target, need not be unit length) at
  // the centre of the box, far enough back that the whole box fits in view at `aspect`; near/far
  // planes bracket the box. When viewDirection is parallel to +z the up vector becomes +y.
  static Camera lookAtBox(const glm::vec3& lo, const glm::vec3& hi,
                          const glm::vec3& viewDirection = glm::vec3(-1.0f, 1.5f, -0.8f),
                          float aspect = 4.0f / 3.0f, float fovYDegrees = 50.0f);
  // An orthographic camera looking straight down (-z) on the box, +y (north) up in the image,
  // framing the whole box footprint at `aspect` with a small margin.
  static Camera topDown(const glm::vec3& lo, const glm::vec3& hi, float aspect = 4.0f / 3.0f);
};

}  // namespace bsvr::render
