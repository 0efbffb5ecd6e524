#include "bsvr/scene/TargetModel.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

#include "bsvr/io/MeshImport.h"

namespace bsvr::scene {

std::optional<double> closedMeshVolume(const core::Mesh& mesh) {
  if (mesh.indices.size() < 12) return std::nullopt;
  // Join vertices by exact position: importers split vertices at UV and normal seams, which must not
  // open the surface.
  std::map<std::tuple<float, float, float>, std::uint32_t> ids;
  std::vector<std::uint32_t> weld(mesh.positions.size());
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const glm::vec3& p = mesh.positions[i];
    weld[i] = ids.emplace(std::tuple{p.x, p.y, p.z}, static_cast<std::uint32_t>(ids.size())).first->second;
  }
  // Directed edge counts: a closed, consistently wound surface uses each edge once in each direction.
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  double volume = 0.0;
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::array<std::uint32_t, 3> v = {weld[mesh.indices[t]], weld[mesh.indices[t + 1]], weld[mesh.indices[t + 2]]};
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) continue;  // degenerate: adds no area, no edge
    for (int e = 0; e < 3; ++e) ++edges[{v[e], v[(e + 1) % 3]}];
    const glm::dvec3 a = mesh.positions[mesh.indices[t]], b = mesh.positions[mesh.indices[t + 1]],
                     c = mesh.positions[mesh.indices[t + 2]];
    volume += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) return std::nullopt;
    auto back = edges.find({e.second, e.first});
    if (back == edges.end() || back->second != 1) return std::nullopt;
  }
  return std::abs(volume);
}

core::Result<PreparedTarget> prepareTarget(const TargetSpec& spec, core::Model model) {
  const std::string file = spec.model.string();
  if (model.triangleCount() == 0) return core::fail("scene::prepareTarget(): {}: the model has no triangles", file);
  const double unit = unitToMetres(spec.units).value_or(0.0);
  if (unit <= 0.0) return core::fail("scene::prepareTarget(): {}: unknown units '{}'", file, spec.units);

  // Scale and up axis first, so the bounding box below is in metres, z up.
  glm::dmat4 fix = glm::scale(glm::dmat4(1.0), glm::dvec3(unit * spec.scale));
  if (spec.upAxis == 'y')  // (x, y, z) -> (x, -z, y): y up becomes z up, as glTF readers do
    fix = glm::rotate(glm::dmat4(1.0), glm::radians(90.0), glm::dvec3(1, 0, 0)) * fix;
  core::Model wrapped = model;
  auto wrap = [&](const glm::dmat4& m) {
    core::Node root;
    root.name = spec.name;
    root.local = glm::mat4(m);
    root.children = model.roots;
    wrapped = model;
    wrapped.nodes.push_back(root);
    wrapped.roots = {static_cast<int>(wrapped.nodes.size() - 1)};
  };
  wrap(fix);
  core::Mesh flat = wrapped.flatten();
  glm::vec3 lo, hi;
  if (!flat.bounds(lo, hi) || !std::isfinite(lo.x) || !std::isfinite(hi.x) || !std::isfinite(lo.y) ||
      !std::isfinite(hi.y) || !std::isfinite(lo.z) || !std::isfinite(hi.z))
    return core::fail("scene::prepareTarget(): {}: the model's bounds are not finite", file);
  const glm::dvec3 extent = glm::dvec3(hi) - glm::dvec3(lo);
  if (extent.x <= 0.0 || extent.y <= 0.0 || extent.z <= 0.0)
    return core::fail("scene::prepareTarget(): {}: the model is flat ({} x {} x {} m); a target needs a volume", file,
                      extent.x, extent.y, extent.z);
  glm::dmat4 place(1.0);
  if (spec.baseCentreOrigin) {
    const glm::dvec3 base(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
    place = glm::translate(glm::dmat4(1.0), -base);
  }
  place = glm::rotate(glm::dmat4(1.0), glm::radians(spec.yawOffsetDeg), glm::dvec3(0, 0, 1)) * place;
  wrap(place * fix);

  PreparedTarget out;
  flat = wrapped.flatten();
  flat.bounds(lo, hi);
  out.size = glm::dvec3(hi) - glm::dvec3(lo);
  if (auto v = closedMeshVolume(flat)) {
    out.volumeM3 = *v;
    out.volumeMethod = "closed mesh";
  }
  if (out.volumeM3 <= 0.0) {
    out.volumeM3 = extent.x * extent.y * extent.z;
    out.volumeMethod = "bounding box (mesh not closed)";
  }
  const PhysicalProperties& ph = spec.physics;
  out.massKg = ph.massKg ? *ph.massKg : ph.densityKgM3.value_or(PhysicalProperties::kDefaultDensity) * out.volumeM3;
  out.triangles = wrapped.triangleCount();
  for (const core::Mesh& m : wrapped.meshes) out.textures += m.textures.size();
  out.model = std::move(wrapped);
  return out;
}

core::Result<PreparedTarget> prepareTarget(const TargetSpec& spec) {
  auto model = io::readMesh(spec.model);
  if (!model) return core::fail("scene::prepareTarget(): {}", model.message());
  return prepareTarget(spec, std::move(*model));
}

}  // namespace bsvr::scene
