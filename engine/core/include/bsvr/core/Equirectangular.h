// engine/core: the pixel <-> direction mapping of the equirectangular panoramas, written down once so
// that the simulator, the mapper (panorama colouring, markers) and the tests agree (core/RobotPlatform.h states it in words).
// Panorama camera frame: x forward, y left, z up. Continuous pixel coordinates have the centre of
// pixel (col, row) at (col + 0.5, row + 0.5):
//   azimuth   = pi * (1 - 2 u / width)     (0 at u = width / 2, +pi/2 at u = width / 4: to the left)
//   elevation = pi * (1/2 - v / height)    (+pi/2 at the top edge, 0 at v = height / 2)
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace bsvr::core {

// Unit direction (panorama camera frame) through the continuous pixel position (u, v).
glm::dvec3 equirectDirection(double u, double v, int width, int height);
// Continuous pixel position (u, v) of a direction (need not be unit); u in [0, width).
glm::dvec2 equirectPixel(const glm::dvec3& direction, int width, int height);

}  // namespace bsvr::core
