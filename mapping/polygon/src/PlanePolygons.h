// mapping/polygon (private): the per-plane half of the pipeline — rasterising a plane's inliers in
// plane coordinates, tracing and simplifying the pieces' contours with holes, triangulating them and
// baking their textures — and the small plane-fitting helpers both halves share.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "bsvr/core/PointCloud.h"
#include "bsvr/mapping/polygon/Polygonizer.h"

namespace bsvr::mapping::detail {

// Sums of 1, x and x x^T of a point set (relative to a reference point, for precision), enough for
// an exact least-squares plane.
struct Moments {
  double n = 0.0;
  glm::dvec3 s{0.0};
  double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;

  void add(const glm::dvec3& p) {
    n += 1.0;
    s += p;
    xx += p.x * p.x; xy += p.x * p.y; xz += p.x * p.z;
    yy += p.y * p.y; yz += p.y * p.z; zz += p.z * p.z;
  }
  void add(const Moments& o) {
    n += o.n;
    s += o.s;
    xx += o.xx; xy += o.xy; xz += o.xz; yy += o.yy; yz += o.yz; zz += o.zz;
  }
  glm::dvec3 mean() const { return s / n; }
};

// Least-squares plane of the moments: unit normal (sign arbitrary), the mean, and the mean squared
// distance of the points to the plane (smallest covariance eigenvalue); also the middle eigenvalue,
// which tells a line-like set from a plane.
struct PlaneFit {
  glm::dvec3 normal{0.0, 0.0, 1.0};
  glm::dvec3 mean{0.0};
  double meanSquare = 0.0;
  double middle = 0.0;
};
PlaneFit fitPlane(const Moments& m);

// Signed area (counter-clockwise positive).
double signedArea(const std::vector<glm::dvec2>& ring);

// Builds plane.polygons, plane.mesh and plane.area from the plane's inliers (indices into cloud);
// plane.plane and the frame must be set. refOrigin is added back to the frame origin for the mesh.
// Returns false when no piece is left.
bool buildPlanePolygons(const core::PointCloud& cloud, const std::vector<std::uint32_t>& indices,
                        const PolygonOptions& options, PolygonPlane& plane);

}  // namespace bsvr::mapping::detail
