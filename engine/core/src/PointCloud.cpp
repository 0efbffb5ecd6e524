#include "bsvr/core/PointCloud.h"

#include <glm/common.hpp>

#include <cmath>

namespace bsvr::core {

void PointCloud::reserve(std::size_t n, bool withColors, bool withNormals) {
  positions.reserve(n);
  if (withColors) colors.reserve(n);
  if (withNormals) normals.reserve(n);
}

Status PointCloud::validate() const {
  if (!colors.empty() && colors.size() != positions.size())
    return fail("PointCloud: {} colours for {} points", colors.size(), positions.size());
  if (!normals.empty() && normals.size() != positions.size())
    return fail("PointCloud: {} normals for {} points", normals.size(), positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return fail("PointCloud: point {} is not finite", i);
  }
  return {};
}

bool PointCloud::bounds(glm::vec3& lo, glm::vec3& hi) const {
  if (positions.empty()) return false;
  lo = hi = positions.front();
  for (const glm::vec3& p : positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return true;
}

}  // namespace bsvr::core
