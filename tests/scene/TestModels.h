// Test models written on the fly: an axis-aligned box (closed, outward winding) whose corners are
// known, so normalisation, volume and placement can be checked exactly.
#pragma once
#include <glm/vec3.hpp>

#include <filesystem>

#include "bsvr/core/Mesh.h"
#include "bsvr/io/Gltf.h"

namespace bsvr::test {

inline core::Mesh boxMesh(const glm::vec3& lo, const glm::vec3& hi) {
  core::Mesh m;
  m.name = "box";
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  // Outward-facing quads (counter-clockwise seen from outside), two triangles each.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    for (int k : {q[0], q[1], q[2], q[0], q[2], q[3]}) m.indices.push_back(static_cast<std::uint32_t>(k));
  }
  m.computeNormals();
  core::Material mat;
  mat.name = "paint";
  mat.baseColor = {0.8f, 0.3f, 0.2f, 1.0f};
  m.materials.push_back(mat);
  return m;
}

inline core::Model boxModel(const glm::vec3& lo, const glm::vec3& hi) {
  core::Model model;
  model.addMeshNode(boxMesh(lo, hi), "box");
  return model;
}

}  // namespace bsvr::test
