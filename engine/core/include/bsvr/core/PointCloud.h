// engine/core: a point cloud as plain arrays. colors and normals are either empty or one per point.
#pragma once
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::core {

struct PointCloud {
  std::vector<glm::vec3> positions;
  std::vector<glm::u8vec3> colors;  // sRGB 0..255
  std::vector<glm::vec3> normals;   // unit length

  std::size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool hasColors() const { return !colors.empty(); }
  bool hasNormals() const { return !normals.empty(); }
  void reserve(std::size_t n, bool withColors, bool withNormals);
  // Checks that the optional arrays match the positions and that every value is finite.
  Status validate() const;
  // Axis-aligned bounds; returns false for an empty cloud.
  bool bounds(glm::vec3& lo, glm::vec3& hi) const;
};

// Axis-aligned bounds of a point set; false (lo, hi untouched) when it is empty.
bool bounds(const std::vector<glm::vec3>& points, glm::vec3& lo, glm::vec3& hi);

// The permutation that orders points along a Morton (Z-order) curve over their bounding cube
// (21 bits per axis): nearby points end up nearby in memory, which speeds up rasterising (llvmpipe
// draws a Morton-ordered cloud 1.5-2.5x faster) and cache-bound neighbour queries.
std::vector<std::uint32_t> mortonOrder(const std::vector<glm::vec3>& positions);

}  // namespace bsvr::core
