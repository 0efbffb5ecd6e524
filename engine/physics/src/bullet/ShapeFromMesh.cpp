// Collision shapes from triangle meshes: one convex hull (simplified with btShapeHull), or a convex
// decomposition with Bullet extras' HACD (Khaled Mamou's hierarchical approximate convex
// decomposition) for concave furniture.
#include <BulletCollision/CollisionShapes/btShapeHull.h>
#include <btBulletCollisionCommon.h>
#include <HACD/hacdHACD.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <map>
#include <tuple>

#include "bsvr/physics/World.h"
#include "bullet/Geometry.h"

namespace bsvr::physics {
namespace {

// Reduces a point set to at most maxVertices hull vertices (btShapeHull samples 42 directions, so
// more than that is kept as the plain hull).
std::vector<glm::dvec3> simplifyHull(const std::vector<glm::dvec3>& hull, int maxVertices) {
  if (int(hull.size()) <= maxVertices) return hull;
  btConvexHullShape shape;
  for (const auto& p : hull) shape.addPoint(btVector3(p.x, p.y, p.z), false);
  shape.recalcLocalAabb();
  shape.setMargin(0.0);
  btShapeHull simplifier(&shape);
  if (!simplifier.buildHull(0.0) || simplifier.numVertices() < 4) return hull;
  std::vector<glm::dvec3> out;
  for (int i = 0; i < simplifier.numVertices(); ++i) {
    const btVector3& v = simplifier.getVertexPointer()[i];
    out.emplace_back(v.x(), v.y(), v.z());
  }
  return out;
}

}  // namespace

core::Result<Shape> shapeFromMesh(const core::Mesh& mesh, const ShapeFromMeshOptions& options) {
  const std::string what = fmt::format("physics::shapeFromMesh(): mesh '{}'", mesh.name);
  if (mesh.triangleCount() == 0) return core::fail("{}: no triangles", what);
  if (mesh.indices.size() % 3 != 0) return core::fail("{}: {} indices is not a whole number of triangles", what, mesh.indices.size());
  if (options.maxHullVertices < 4) return core::fail("{}: maxHullVertices {} must be >= 4", what, options.maxHullVertices);
  if (!(options.scale.x > 0 && options.scale.y > 0 && options.scale.z > 0))
    return core::fail("{}: scale must be > 0", what);
  std::vector<glm::dvec3> points;
  points.reserve(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::dvec3 p = glm::dvec3(mesh.positions[i]) * options.scale;
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return core::fail("{}: vertex {} is not finite", what, i);
    points.push_back(p);
  }
  for (std::size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] >= points.size())
      return core::fail("{}: index {} = {} is out of range ({} vertices)", what, i, mesh.indices[i], points.size());

  // Only referenced vertices count.
  std::vector<char> used(points.size(), 0);
  for (auto i : mesh.indices) used[i] = 1;
  std::vector<glm::dvec3> referenced;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (used[i]) referenced.push_back(points[i]);
  auto whole = detail::computeHull(referenced, what);
  if (!whole) return whole.error();

  if (options.method == ShapeFromMeshOptions::Method::ConvexHull)
    return Shape::convexHull(simplifyHull(whole->vertices, options.maxHullVertices));

  if (options.minParts < 1) return core::fail("{}: minParts {} must be >= 1", what, options.minParts);
  if (!(options.concavity > 0.0)) return core::fail("{}: concavity {} must be > 0", what, options.concavity);
  // HACD walks the triangle adjacency graph, so vertices split for normals/uvs (glTF) are welded
  // first, at a micrometre-per-metre tolerance of the mesh size.
  glm::dvec3 lo(1e300), hi(-1e300);
  for (const auto& p : referenced) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const double diag = glm::length(hi - lo);
  const double cell = 1e-6 * diag;
  std::map<std::tuple<long long, long long, long long>, long> weld;
  std::vector<HACD::Vec3<HACD::Real>> hp;
  std::vector<long> remap(points.size(), -1);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!used[i]) continue;
    const auto key = std::make_tuple(std::llround(points[i].x / cell), std::llround(points[i].y / cell),
                                     std::llround(points[i].z / cell));
    auto [it, inserted] = weld.emplace(key, long(hp.size()));
    if (inserted) hp.emplace_back(points[i].x, points[i].y, points[i].z);
    remap[i] = it->second;
  }
  std::vector<HACD::Vec3<long>> ht;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const long a = remap[mesh.indices[t]], b = remap[mesh.indices[t + 1]], c = remap[mesh.indices[t + 2]];
    if (a == b || b == c || a == c) continue;
    ht.emplace_back(a, b, c);
  }
  if (ht.empty()) return core::fail("{}: every triangle is degenerate", what);

  HACD::HACD hacd;
  hacd.SetPoints(hp.data());
  hacd.SetNPoints(hp.size());
  hacd.SetTriangles(ht.data());
  hacd.SetNTriangles(ht.size());
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  // HACD normalises the mesh to `scale` units across; the concavity is given in those units.
  const double scale = 1000.0;
  hacd.SetScaleFactor(scale);
  hacd.SetNClusters(std::size_t(options.minParts));
  hacd.SetNVerticesPerCH(std::size_t(options.maxHullVertices));
  hacd.SetConcavity(options.concavity * scale);
  hacd.SetConnectDist(30.0);  // joins disconnected pieces closer than 3% of the size
  hacd.SetAddExtraDistPoints(false);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(false);
  if (!hacd.Compute()) return core::fail("{}: HACD convex decomposition failed", what);

  Shape shape;
  for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
    const std::size_t np = hacd.GetNPointsCH(c), nt = hacd.GetNTrianglesCH(c);
    std::vector<HACD::Vec3<HACD::Real>> cp(np);
    std::vector<HACD::Vec3<long>> ct(nt);
    if (np < 4 || !hacd.GetCH(c, cp.data(), ct.data())) continue;
    std::vector<glm::dvec3> part;
    for (const auto& p : cp) part.emplace_back(p.X(), p.Y(), p.Z());
    // Flat pieces (a single panel of a thin part) carry no volume: drop them.
    if (!detail::computeHull(part, what)) continue;
    shape.parts.push_back(Shape::convexHull(simplifyHull(part, options.maxHullVertices)).parts[0]);
  }
  if (shape.parts.empty()) return core::fail("{}: HACD produced no solid part", what);
  return shape;
}

}  // namespace bsvr::physics
