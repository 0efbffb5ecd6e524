// engine/core: triangle meshes and models (a node hierarchy over meshes), as plain data.
// A Mesh owns its materials and textures so that it can be handed around alone; a Model is what a
// glTF file holds: meshes plus named nodes with local transforms and optional JSON extras.
#pragma once
#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bsvr/core/Image.h"
#include "bsvr/core/Result.h"

namespace bsvr::core {

struct Texture {
  std::string name;
  ImageU8 image;  // RGB8 or RGBA8
  bool operator==(const Texture&) const = default;
};

struct Material {
  std::string name;
  glm::vec4 baseColor{1.0f};  // linear RGBA factor, multiplied with the texture
  int baseColorTexture = -1;  // index into Mesh::textures, -1 = none
  float metallic = 0.0f;
  float roughness = 1.0f;
  bool doubleSided = false;
  bool operator==(const Material&) const = default;
};

// A range of Mesh::indices drawn with one material.
struct Submesh {
  std::uint32_t firstIndex = 0;
  std::uint32_t indexCount = 0;
  int material = -1;  // index into Mesh::materials, -1 = default grey
  bool operator==(const Submesh&) const = default;
};

struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;    // empty or one per vertex
  std::vector<glm::vec2> uvs;        // empty or one per vertex (glTF convention: v down)
  std::vector<glm::u8vec4> colors;   // empty or one per vertex
  std::vector<std::uint32_t> indices;  // triangle list
  std::vector<Submesh> submeshes;      // empty = all indices, material 0 if any
  std::vector<Material> materials;
  std::vector<Texture> textures;

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return indices.size() / 3; }
  Status validate() const;
  // Area-weighted smooth normals from the triangles (overwrites normals).
  void computeNormals();
  // Appends another mesh transformed by `transform`, remapping its materials and textures.
  void append(const Mesh& other, const glm::mat4& transform = glm::mat4(1.0f));
  bool bounds(glm::vec3& lo, glm::vec3& hi) const;
};

struct Node {
  std::string name;
  glm::mat4 local{1.0f};       // transform to the parent frame
  int mesh = -1;               // index into Model::meshes, -1 = none
  std::vector<int> children;   // indices into Model::nodes
  std::string extrasJson;      // glTF "extras", as JSON text ("" = none)
};

struct Model {
  std::vector<Mesh> meshes;
  std::vector<Node> nodes;
  std::vector<int> roots;  // top-level nodes of the scene

  // Node-to-model transform for every node (parents applied).
  std::vector<glm::mat4> worldTransforms() const;
  // All meshes instanced by the node tree, merged into one mesh in model coordinates.
  Mesh flatten() const;
  // Adds a root node holding `mesh`; returns the node index.
  int addMeshNode(Mesh mesh, const std::string& nodeName, const glm::mat4& local = glm::mat4(1.0f),
                  const std::string& extrasJson = {});
  std::size_t triangleCount() const;  // over instanced meshes
  std::size_t vertexCount() const;
  Status validate() const;
};

}  // namespace bsvr::core
