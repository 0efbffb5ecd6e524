// Shape factories (plain data; the geometry work is in bullet/MassProperties.cpp).
#include <utility>

#include "bsvr/physics/World.h"

namespace bsvr::physics {

Shape Shape::box(const glm::dvec3& halfExtents, const core::Pose& local) {
  ShapePart p;
  p.kind = ShapePart::Kind::Box;
  p.halfExtents = halfExtents;
  p.local = local;
  return Shape{{std::move(p)}};
}

Shape Shape::sphere(double radius, const core::Pose& local) {
  ShapePart p;
  p.kind = ShapePart::Kind::Sphere;
  p.radius = radius;
  p.local = local;
  return Shape{{std::move(p)}};
}

Shape Shape::cylinder(double radius, double halfHeight, const core::Pose& local) {
  ShapePart p;
  p.kind = ShapePart::Kind::Cylinder;
  p.radius = radius;
  p.halfHeight = halfHeight;
  p.local = local;
  return Shape{{std::move(p)}};
}

Shape Shape::capsule(double radius, double halfHeight, const core::Pose& local) {
  ShapePart p;
  p.kind = ShapePart::Kind::Capsule;
  p.radius = radius;
  p.halfHeight = halfHeight;
  p.local = local;
  return Shape{{std::move(p)}};
}

Shape Shape::convexHull(std::vector<glm::dvec3> points, const core::Pose& local) {
  ShapePart p;
  p.kind = ShapePart::Kind::ConvexHull;
  p.points = std::move(points);
  p.local = local;
  return Shape{{std::move(p)}};
}

}  // namespace bsvr::physics
