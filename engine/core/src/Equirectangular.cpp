#include "bsvr/core/Equirectangular.h"

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

namespace bsvr::core {

glm::dvec3 equirectDirection(double u, double v, int width, int height) {
  const double az = std::numbers::pi * (1.0 - 2.0 * u / width);
  const double el = std::numbers::pi * (0.5 - v / height);
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

glm::dvec2 equirectPixel(const glm::dvec3& d, int width, int height) {
  const double az = std::atan2(d.y, d.x);
  const double el = std::atan2(d.z, std::hypot(d.x, d.y));
  double u = (1.0 - az / std::numbers::pi) * 0.5 * width;
  if (u >= width) u -= width;
  if (u < 0) u += width;
  const double v = (0.5 - el / std::numbers::pi) * height;
  return {u, v};
}

}  // namespace bsvr::core
