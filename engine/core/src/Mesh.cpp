#include "bsvr/core/Mesh.h"
#include "bsvr/core/PointCloud.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include <cmath>
#include <functional>

namespace bsvr::core {

Status Mesh::validate() const {
  const std::size_t n = positions.size();
  if (!normals.empty() && normals.size() != n) return fail("Mesh '{}': {} normals for {} vertices", name, normals.size(), n);
  if (!uvs.empty() && uvs.size() != n) return fail("Mesh '{}': {} UVs for {} vertices", name, uvs.size(), n);
  if (!colors.empty() && colors.size() != n) return fail("Mesh '{}': {} colours for {} vertices", name, colors.size(), n);
  if (indices.size() % 3 != 0) return fail("Mesh '{}': {} indices is not a multiple of 3", name, indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= n) return fail("Mesh '{}': index {} = {} out of range ({} vertices)", name, i, indices[i], n);
  for (std::size_t s = 0; s < submeshes.size(); ++s) {
    const Submesh& sm = submeshes[s];
    if (static_cast<std::size_t>(sm.firstIndex) + sm.indexCount > indices.size())
      return fail("Mesh '{}': submesh {} runs past the index array", name, s);
    if (sm.material >= static_cast<int>(materials.size()))
      return fail("Mesh '{}': submesh {} uses material {} of {}", name, s, sm.material, materials.size());
  }
  for (std::size_t m = 0; m < materials.size(); ++m)
    if (materials[m].baseColorTexture >= static_cast<int>(textures.size()))
      return fail("Mesh '{}': material {} uses texture {} of {}", name, m, materials[m].baseColorTexture, textures.size());
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3& p = positions[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      return fail("Mesh '{}': vertex {} is not finite", name, i);
  }
  return {};
}

void Mesh::computeNormals() {
  normals.assign(positions.size(), glm::vec3(0.0f));
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const glm::vec3& a = positions[indices[t]];
    const glm::vec3& b = positions[indices[t + 1]];
    const glm::vec3& c = positions[indices[t + 2]];
    const glm::vec3 n = glm::cross(b - a, c - a);  // length = 2 * area: area weighting for free
    for (int k = 0; k < 3; ++k) normals[indices[t + k]] += n;
  }
  for (glm::vec3& n : normals) {
    const float l = glm::length(n);
    n = l > 0.0f ? n / l : glm::vec3(0, 0, 1);
  }
}

void Mesh::append(const Mesh& other, const glm::mat4& transform) {
  const auto base = static_cast<std::uint32_t>(positions.size());
  const int materialBase = static_cast<int>(materials.size());
  const int textureBase = static_cast<int>(textures.size());
  // Optional arrays stay either empty or one per vertex after the append.
  const bool wantNormals = !normals.empty() || !other.normals.empty();
  const bool wantUvs = !uvs.empty() || !other.uvs.empty();
  const bool wantColors = !colors.empty() || !other.colors.empty();
  if (wantNormals && normals.empty()) normals.assign(base, glm::vec3(0, 0, 1));
  if (wantUvs && uvs.empty()) uvs.assign(base, glm::vec2(0));
  if (wantColors && colors.empty()) colors.assign(base, glm::u8vec4(255));

  const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(transform)));
  for (std::size_t i = 0; i < other.positions.size(); ++i) {
    positions.push_back(glm::vec3(transform * glm::vec4(other.positions[i], 1.0f)));
    if (wantNormals)
      normals.push_back(other.normals.empty() ? glm::vec3(0, 0, 1) : glm::normalize(normalMatrix * other.normals[i]));
    if (wantUvs) uvs.push_back(other.uvs.empty() ? glm::vec2(0) : other.uvs[i]);
    if (wantColors) colors.push_back(other.colors.empty() ? glm::u8vec4(255) : other.colors[i]);
  }

  // Existing geometry without submeshes becomes one explicit submesh so ranges stay meaningful.
  if (submeshes.empty() && !indices.empty())
    submeshes.push_back({0, static_cast<std::uint32_t>(indices.size()), materials.empty() ? -1 : 0});
  const auto indexBase = static_cast<std::uint32_t>(indices.size());
  for (std::uint32_t idx : other.indices) indices.push_back(idx + base);
  if (other.submeshes.empty()) {
    if (!other.indices.empty())
      submeshes.push_back({indexBase, static_cast<std::uint32_t>(other.indices.size()),
                           other.materials.empty() ? -1 : materialBase});
  } else {
    for (const Submesh& sm : other.submeshes)
      submeshes.push_back({indexBase + sm.firstIndex, sm.indexCount, sm.material < 0 ? -1 : sm.material + materialBase});
  }
  for (Material m : other.materials) {
    if (m.baseColorTexture >= 0) m.baseColorTexture += textureBase;
    materials.push_back(std::move(m));
  }
  textures.insert(textures.end(), other.textures.begin(), other.textures.end());
}

bool Mesh::bounds(glm::vec3& lo, glm::vec3& hi) const { return core::bounds(positions, lo, hi); }

std::vector<glm::mat4> Model::worldTransforms() const {
  std::vector<glm::mat4> world(nodes.size(), glm::mat4(1.0f));
  std::vector<char> visited(nodes.size(), 0);
  std::function<void(int, const glm::mat4&)> visit = [&](int n, const glm::mat4& parent) {
    if (n < 0 || n >= static_cast<int>(nodes.size()) || visited[n]) return;  // cycles are rejected by validate()
    visited[n] = 1;
    world[n] = parent * nodes[n].local;
    for (int c : nodes[n].children) visit(c, world[n]);
  };
  for (int r : roots) visit(r, glm::mat4(1.0f));
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (!visited[n]) visit(static_cast<int>(n), glm::mat4(1.0f));
  return world;
}

Mesh Model::flatten() const {
  Mesh out;
  out.name = "flattened";
  const std::vector<glm::mat4> world = worldTransforms();
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (nodes[n].mesh >= 0 && nodes[n].mesh < static_cast<int>(meshes.size())) out.append(meshes[nodes[n].mesh], world[n]);
  return out;
}

int Model::addMeshNode(Mesh mesh, const std::string& nodeName, const glm::mat4& local, const std::string& extrasJson) {
  meshes.push_back(std::move(mesh));
  Node node;
  node.name = nodeName;
  node.local = local;
  node.mesh = static_cast<int>(meshes.size()) - 1;
  node.extrasJson = extrasJson;
  nodes.push_back(std::move(node));
  roots.push_back(static_cast<int>(nodes.size()) - 1);
  return roots.back();
}

std::size_t Model::triangleCount() const {
  std::size_t n = 0;
  for (const Node& node : nodes)
    if (node.mesh >= 0 && node.mesh < static_cast<int>(meshes.size())) n += meshes[node.mesh].triangleCount();
  return n;
}

std::size_t Model::vertexCount() const {
  std::size_t n = 0;
  for (const Node& node : nodes)
    if (node.mesh >= 0 && node.mesh < static_cast<int>(meshes.size())) n += meshes[node.mesh].vertexCount();
  return n;
}

Status Model::validate() const {
  for (std::size_t i = 0; i < meshes.size(); ++i)
    if (Status s = meshes[i].validate(); !s) return s;
  std::vector<int> parents(nodes.size(), 0);
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    if (nodes[n].mesh >= static_cast<int>(meshes.size()))
      return fail("Model: node {} '{}' uses mesh {} of {}", n, nodes[n].name, nodes[n].mesh, meshes.size());
    for (int c : nodes[n].children) {
      if (c < 0 || c >= static_cast<int>(nodes.size()) || c == static_cast<int>(n))
        return fail("Model: node {} '{}' has invalid child {}", n, nodes[n].name, c);
      if (++parents[c] > 1) return fail("Model: node {} has more than one parent", c);
    }
  }
  for (int r : roots)
    if (r < 0 || r >= static_cast<int>(nodes.size())) return fail("Model: root {} out of range", r);
  return {};
}

}  // namespace bsvr::core
