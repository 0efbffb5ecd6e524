// engine/physics (private): convex hulls and mass properties of shapes, computed with Bullet's
// btConvexHullComputer. Everything here is in double precision; volumes and inertias are for unit
// density (the caller scales by mass / volume).
#pragma once
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <string>
#include <vector>

#include "bsvr/core/Result.h"
#include "bsvr/physics/World.h"

namespace bsvr::physics::detail {

struct Hull {
  std::vector<glm::dvec3> vertices;
  std::vector<std::array<int, 3>> triangles;  // fan-triangulated faces
};
// Fails when the points are fewer than 4, not finite, or span no volume. `what` prefixes messages.
core::Result<Hull> computeHull(const std::vector<glm::dvec3>& points, const std::string& what);

struct MassData {
  double volume = 0.0;
  glm::dvec3 com{0.0};      // body frame
  glm::dmat3 inertia{0.0};  // about com, body frame, unit density
};
core::Result<MassData> partMass(const ShapePart& part, const std::string& what);
core::Result<MassData> shapeMass(const Shape& shape, const std::string& what);

}  // namespace bsvr::physics::detail
