#include "bsvr/core/PointCloud.h"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <utility>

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

bool PointCloud::bounds(glm::vec3& lo, glm::vec3& hi) const { return core::bounds(positions, lo, hi); }

bool bounds(const std::vector<glm::vec3>& points, glm::vec3& lo, glm::vec3& hi) {
  if (points.empty()) return false;
  lo = hi = points.front();
  for (const glm::vec3& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return true;
}

namespace {
// Spreads the low 21 bits of v so that two zero bits separate each (for 63-bit Morton codes).
std::uint64_t spreadBits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}
}  // namespace

std::vector<std::uint32_t> mortonOrder(const std::vector<glm::vec3>& positions) {
  BSVR_ASSERT(positions.size() <= 0xffffffffULL, "mortonOrder(): more than 2^32 points");
  std::vector<std::uint32_t> order(positions.size());
  glm::vec3 lo, hi;
  if (!core::bounds(positions, lo, hi)) return order;
  const glm::vec3 extent = glm::max(hi - lo, glm::vec3(1e-9f));
  const double scale = 2097151.0 / std::max({extent.x, extent.y, extent.z});  // one cube: cells stay cubic
  const auto cell = [&](float v) { return static_cast<std::uint64_t>(std::clamp(v * scale, 0.0, 2097151.0)); };
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const glm::vec3 q = positions[i] - lo;
    keys[i] = {spreadBits(cell(q.x)) | spreadBits(cell(q.y)) << 1 | spreadBits(cell(q.z)) << 2,
               static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end());
  for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].second;
  return order;
}

}  // namespace bsvr::core
