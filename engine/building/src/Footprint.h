// engine/building (private): 2D footprints of walls and markers, the junctions between walls and
// the overlap test shared by validation, mesh generation and grid rasterisation, so that the three
// agree exactly on where a wall is.
#pragma once
#include <glm/vec2.hpp>

#include <cstddef>
#include <string>
#include <vector>

#include "bsvr/building/Description.h"

namespace bsvr::building {

// centre + s * axis + n * normal with |s| <= halfLength, |n| <= halfWidth; axis and normal are unit
// and normal = axis rotated by +90 degrees.
struct OrientedRect {
  glm::dvec2 centre{0.0};
  glm::dvec2 axis{1.0, 0.0};
  double halfLength = 0.0;
  double halfWidth = 0.0;
  glm::dvec2 normal() const { return {-axis.y, axis.x}; }
  void corners(glm::dvec2 out[4]) const;
};

// Separating-axis test; touching rectangles (overlap below `tolerance`) do not overlap.
bool overlaps(const OrientedRect& a, const OrientedRect& b, double tolerance = 1e-6);
bool contains(const OrientedRect& r, const glm::dvec2& p, double tolerance = 1e-6);

struct WallFrame {
  glm::dvec2 origin{0.0};  // the wall's `from`
  glm::dvec2 axis{1.0, 0.0};
  glm::dvec2 normal{0.0, 1.0};  // left of from -> to
  double length = 0.0;
  double thickness = 0.0;
  glm::dvec2 at(double s, double n) const { return origin + s * axis + n * normal; }
};
WallFrame wallFrame(const WallSpec& wall);

// The wall's solid footprint between s = lo and s = hi (metres along the wall from `from`).
OrientedRect wallPieceRect(const WallSpec& wall, double lo, double hi);
// The whole wall, extended by thickness/2 at both ends.
OrientedRect wallRect(const WallSpec& wall);

// A stretch [lo, hi] along wall `i` taken by another wall that joins it; side: +1 left, -1 right,
// 0 both (wall i ends inside the other).
struct Junction {
  std::size_t wall = 0;
  double lo = 0.0;
  double hi = 0.0;
  int side = 0;
};
std::vector<Junction> junctionsOf(const Description& d, std::size_t i);

// True when the end cap of wall i at `atEnd` (false: at `from`) lies inside another wall, so it is
// hidden and left out of the mesh.
bool endBuried(const Description& d, std::size_t i, bool atEnd);

// What validate() would reject ("walls[2].doors[0]: width 0.0 must be positive"), "" when valid.
std::string descriptionProblem(const Description& d);

// Side of the printed marker square (black square plus one white module each side).
double markerQuadSide(const Description& d);
OrientedRect markerRect(const FurnitureSpot& spot, double side);

}  // namespace bsvr::building
