// engine/sim: the exact 2D geometry the simulated lasers and the robot's body see — the segments
// where a horizontal plane cuts the building's triangle mesh — in a uniform grid, for exact ray casts
// (laser beams) and circle contact tests (the robot's footprint against the walls). Slicing is
// generic (any triangle soup); a triangle lying in the plane contributes nothing, a vertex on the
// plane counts as above it, so shared edges are never doubled or dropped.
#pragma once
#include <glm/vec2.hpp>

#include <cstdint>
#include <optional>
#include <vector>

#include "bsvr/core/Mesh.h"

namespace bsvr::sim {

struct Segment2 {
  glm::dvec2 a{0.0}, b{0.0};
};

// Segments where the plane z = height cuts the mesh's triangles (mesh coordinates, z up).
std::vector<Segment2> sliceMesh(const core::Mesh& mesh, double height);

class SegmentMap {
 public:
  SegmentMap() = default;
  // cellSize: grid cell edge (metres); ~0.25-0.5 m keeps a few segments per cell in buildings.
  explicit SegmentMap(std::vector<Segment2> segments, double cellSize = 0.25);

  const std::vector<Segment2>& segments() const { return m_segments; }
  bool empty() const { return m_segments.empty(); }

  // Distance along the unit `direction` from `origin` to the first segment, if within maxRange.
  std::optional<double> castRay(const glm::dvec2& origin, const glm::dvec2& direction, double maxRange) const;
  // Smallest distance from `p` to any segment within `radius` (nullopt when none is that close).
  std::optional<double> nearestWithin(const glm::dvec2& p, double radius) const;
  bool intersectsCircle(const glm::dvec2& centre, double radius) const {
    return nearestWithin(centre, radius).has_value();
  }

 private:
  std::vector<Segment2> m_segments;
  glm::dvec2 m_origin{0.0};
  double m_cell = 0.25;
  int m_nx = 0, m_ny = 0;
  std::vector<std::uint32_t> m_cellStart;  // CSR: segments of cell i are m_items[start[i] .. start[i+1])
  std::vector<std::uint32_t> m_items;
};

}  // namespace bsvr::sim
