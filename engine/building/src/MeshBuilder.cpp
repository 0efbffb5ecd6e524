#include "MeshBuilder.h"

#include <glm/geometric.hpp>

namespace bsvr::building {

void addRect(core::Mesh& mesh, const glm::dvec3& corner, const glm::dvec3& right, const glm::dvec3& up, double width,
             double height, const UvMapping& uv) {
  const auto base = static_cast<std::uint32_t>(mesh.positions.size());
  const glm::dvec3 normal = glm::normalize(glm::cross(right, up));
  const glm::dvec3 p[4] = {corner, corner + right * width, corner + right * width + up * height, corner + up * height};
  const glm::dvec2 local[4] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  for (int k = 0; k < 4; ++k) {
    mesh.positions.emplace_back(p[k]);
    mesh.normals.emplace_back(normal);
    if (uv.local) {
      mesh.uvs.emplace_back(local[k]);
    } else {
      mesh.uvs.emplace_back(glm::dot(p[k], right) / uv.size.x, (uv.top - glm::dot(p[k], up)) / uv.size.y);
    }
  }
  for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) mesh.indices.push_back(base + i);
}

void addBox(core::Mesh& mesh, const glm::dvec3& lo, const glm::dvec3& hi, double uvSize) {
  const glm::dvec3 d = hi - lo;
  const glm::dvec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  const UvMapping uv{{uvSize, uvSize}, 0.0, false};
  addRect(mesh, {lo.x, lo.y, hi.z}, X, Y, d.x, d.y, uv);       // top (+z)
  addRect(mesh, {lo.x, hi.y, lo.z}, X, -Y, d.x, d.y, uv);      // bottom (-z)
  addRect(mesh, {hi.x, lo.y, lo.z}, Y, Z, d.y, d.z, uv);       // +x
  addRect(mesh, {lo.x, hi.y, lo.z}, -Y, Z, d.y, d.z, uv);      // -x
  addRect(mesh, {hi.x, hi.y, lo.z}, -X, Z, d.x, d.z, uv);      // +y
  addRect(mesh, {lo.x, lo.y, lo.z}, X, Z, d.x, d.z, uv);       // -y
}

void beginSubmesh(core::Mesh& mesh, int material) {
  finishSubmeshes(mesh);
  mesh.submeshes.push_back({static_cast<std::uint32_t>(mesh.indices.size()), 0, material});
}

void finishSubmeshes(core::Mesh& mesh) {
  if (mesh.submeshes.empty()) return;
  core::Submesh& last = mesh.submeshes.back();
  last.indexCount = static_cast<std::uint32_t>(mesh.indices.size()) - last.firstIndex;
  if (last.indexCount == 0) mesh.submeshes.pop_back();
}

}  // namespace bsvr::building
