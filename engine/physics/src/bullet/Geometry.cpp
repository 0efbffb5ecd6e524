// Convex hulls and uniform-density mass properties (polyhedral volume integrals over the hull's
// tetrahedra; closed forms for the primitives).
#include "bullet/Geometry.h"

#include <LinearMath/btConvexHullComputer.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <numbers>

namespace bsvr::physics::detail {
namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::dmat3 outer(const glm::dvec3& a, const glm::dvec3& b) {
  glm::dmat3 m(0.0);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] = a[r] * b[c];
  return m;
}

// Inertia (unit density, about the part's own centre) of the primitives, in the part frame.
glm::dmat3 diag(double x, double y, double z) {
  glm::dmat3 m(0.0);
  m[0][0] = x;
  m[1][1] = y;
  m[2][2] = z;
  return m;
}

}  // namespace

core::Result<Hull> computeHull(const std::vector<glm::dvec3>& points, const std::string& what) {
  if (points.size() < 4) return core::fail("{}: a convex hull needs at least 4 points, got {}", what, points.size());
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) return core::fail("{}: point {} is not finite", what, i);
    lo = glm::min(lo, points[i]);
    hi = glm::max(hi, points[i]);
  }
  const double diagLen = glm::length(hi - lo);
  if (!(diagLen > 0.0)) return core::fail("{}: all {} points coincide", what, points.size());

  btConvexHullComputer computer;
  computer.compute(&points[0].x, int(sizeof(glm::dvec3)), int(points.size()), 0.0, 0.0);
  Hull hull;
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const btVector3& v = computer.vertices[i];
    hull.vertices.emplace_back(v.x(), v.y(), v.z());
  }
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    std::vector<int> loop;
    const btConvexHullComputer::Edge* e = first;
    do {
      loop.push_back(e->getSourceVertex());
      e = e->getNextEdgeOfFace();
    } while (e != first && loop.size() <= std::size_t(computer.vertices.size()));
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) hull.triangles.push_back({loop[0], loop[k], loop[k + 1]});
  }
  // Flat or collinear point sets give a hull without volume: a collision shape needs one.
  double volume = 0.0;
  glm::dvec3 ref(0.0);
  for (const auto& v : hull.vertices) ref += v;
  if (!hull.vertices.empty()) ref /= double(hull.vertices.size());
  for (const auto& t : hull.triangles)
    volume += std::abs(glm::dot(hull.vertices[t[0]] - ref, glm::cross(hull.vertices[t[1]] - ref, hull.vertices[t[2]] - ref))) / 6.0;
  if (hull.vertices.size() < 4 || !(volume > 1e-9 * diagLen * diagLen * diagLen))
    return core::fail("{}: the {} points are flat or collinear (hull volume {:.3g} m^3), no solid shape", what,
                      points.size(), volume);
  return hull;
}

core::Result<MassData> partMass(const ShapePart& part, const std::string& what) {
  const glm::dmat3 R = glm::mat3_cast(part.local.rotation());
  MassData m;
  glm::dmat3 local(0.0);  // about the part centre, part frame
  glm::dvec3 centre(0.0);  // part frame
  constexpr double pi = std::numbers::pi;
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  switch (part.kind) {
    case ShapePart::Kind::Box: {
      const glm::dvec3 e = part.halfExtents;
      if (!positive(e.x) || !positive(e.y) || !positive(e.z))
        return core::fail("{}: box half extents ({}, {}, {}) must be > 0", what, e.x, e.y, e.z);
      m.volume = 8.0 * e.x * e.y * e.z;
      local = diag(m.volume * (e.y * e.y + e.z * e.z) / 3.0, m.volume * (e.x * e.x + e.z * e.z) / 3.0,
                   m.volume * (e.x * e.x + e.y * e.y) / 3.0);
      break;
    }
    case ShapePart::Kind::Sphere: {
      const double r = part.radius;
      if (!positive(r)) return core::fail("{}: sphere radius {} must be > 0", what, r);
      m.volume = 4.0 / 3.0 * pi * r * r * r;
      const double i = 0.4 * m.volume * r * r;
      local = diag(i, i, i);
      break;
    }
    case ShapePart::Kind::Cylinder: {
      const double r = part.radius, hh = part.halfHeight;
      if (!positive(r) || !positive(hh)) return core::fail("{}: cylinder radius {} and half height {} must be > 0", what, r, hh);
      m.volume = pi * r * r * 2.0 * hh;
      const double ixx = m.volume * (3.0 * r * r + 4.0 * hh * hh) / 12.0;
      local = diag(ixx, ixx, 0.5 * m.volume * r * r);
      break;
    }
    case ShapePart::Kind::Capsule: {
      const double r = part.radius, hh = part.halfHeight;
      if (!positive(r) || !(std::isfinite(hh) && hh >= 0.0))
        return core::fail("{}: capsule radius {} must be > 0 and half height {} >= 0", what, r, hh);
      const double L = 2.0 * hh;
      const double mc = pi * r * r * L, mh = 2.0 / 3.0 * pi * r * r * r;  // cylinder, one hemisphere
      m.volume = mc + 2.0 * mh;
      const double ixx = mc * (L * L / 12.0 + r * r / 4.0) + 2.0 * mh * (0.4 * r * r + L * L / 4.0 + 3.0 * L * r / 8.0);
      local = diag(ixx, ixx, 0.5 * mc * r * r + 2.0 * mh * 0.4 * r * r);
      break;
    }
    case ShapePart::Kind::ConvexHull: {
      auto hull = computeHull(part.points, what);
      if (!hull) return hull.error();
      // Tetrahedra from an interior point; covariance C = sum V/20 (sum v v^T + (sum v)(sum v)^T).
      glm::dvec3 ref(0.0);
      for (const auto& v : hull->vertices) ref += v;
      ref /= double(hull->vertices.size());
      glm::dmat3 C(0.0);
      glm::dvec3 first(0.0);
      double V = 0.0;
      for (const auto& t : hull->triangles) {
        const glm::dvec3 a = hull->vertices[t[0]] - ref, b = hull->vertices[t[1]] - ref, c = hull->vertices[t[2]] - ref;
        const double v = std::abs(glm::dot(a, glm::cross(b, c))) / 6.0;
        const glm::dvec3 s = a + b + c;  // the fourth vertex is ref (0)
        C += (v / 20.0) * (outer(a, a) + outer(b, b) + outer(c, c) + outer(s, s));
        first += v * s / 4.0;
        V += v;
      }
      m.volume = V;
      const glm::dvec3 cRel = first / V;
      C -= V * outer(cRel, cRel);
      const double tr = C[0][0] + C[1][1] + C[2][2];
      local = glm::dmat3(tr) - C;
      centre = ref + cRel;
      break;
    }
  }
  m.com = part.local.apply(centre);
  m.inertia = R * local * glm::transpose(R);
  return m;
}

core::Result<MassData> shapeMass(const Shape& shape, const std::string& what) {
  if (shape.parts.empty()) return core::fail("{}: the shape has no parts", what);
  std::vector<MassData> parts;
  MassData total;
  for (std::size_t i = 0; i < shape.parts.size(); ++i) {
    auto pm = partMass(shape.parts[i], shape.parts.size() > 1 ? fmt::format("{}: part {}", what, i) : what);
    if (!pm) return pm.error();
    total.volume += pm->volume;
    total.com += pm->volume * pm->com;
    parts.push_back(*pm);
  }
  total.com /= total.volume;
  for (const auto& p : parts) {
    const glm::dvec3 d = p.com - total.com;
    total.inertia += p.inertia + p.volume * (glm::dmat3(glm::dot(d, d)) - outer(d, d));
  }
  return total;
}

}  // namespace bsvr::physics::detail

namespace bsvr::physics {
core::Result<MassProperties> massProperties(const Shape& shape) {
  auto m = detail::shapeMass(shape, "physics::massProperties()");
  if (!m) return m.error();
  return MassProperties{m->volume, m->com};
}
}  // namespace bsvr::physics
