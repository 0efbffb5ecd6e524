// Non-glTF mesh formats through assimp. Each assimp node's meshes become the submeshes of one
// core::Mesh (as glTF primitives do), so the node tree maps one-to-one onto core::Node.
#include "bsvr/io/MeshImport.h"

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "FileBytes.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"

namespace bsvr::io {
namespace {

constexpr std::string_view kFn = "io::readMesh()";

glm::mat4 toGlm(const aiMatrix4x4& m) {
  // assimp is row-major (a1..a4 is the first row); glm is column-major.
  return glm::mat4(m.a1, m.b1, m.c1, m.d1, m.a2, m.b2, m.c2, m.d2, m.a3, m.b3, m.c3, m.d3, m.a4, m.b4, m.c4, m.d4);
}

struct Importer {
  const aiScene* scene;
  std::filesystem::path path;
  std::string file;
  std::map<std::string, core::Texture> textureCache;

  core::Result<core::Texture> texture(const aiString& ref, unsigned materialIndex) {
    std::string key = ref.C_Str();
    if (auto it = textureCache.find(key); it != textureCache.end()) return it->second;
    core::Texture tex;
    if (const aiTexture* embedded = scene->GetEmbeddedTexture(ref.C_Str())) {
      tex.name = embedded->mFilename.length ? embedded->mFilename.C_Str() : key;
      if (embedded->mHeight == 0) {  // compressed (PNG, JPEG, ...) bytes
        const auto* p = reinterpret_cast<const std::uint8_t*>(embedded->pcData);
        auto img = decodeImage(std::vector<std::uint8_t>(p, p + embedded->mWidth),
                               fmt::format("{}: embedded texture '{}'", file, key));
        if (!img) return core::fail("{}: {}: material {}: {}", kFn, file, materialIndex, img.message());
        tex.image = std::move(img).value();
      } else {
        tex.image = core::ImageU8(static_cast<int>(embedded->mWidth), static_cast<int>(embedded->mHeight), 4);
        for (std::size_t i = 0; i < tex.image.pixelCount(); ++i) {
          const aiTexel& t = embedded->pcData[i];
          tex.image.data[4 * i] = t.r, tex.image.data[4 * i + 1] = t.g;
          tex.image.data[4 * i + 2] = t.b, tex.image.data[4 * i + 3] = t.a;
        }
      }
    } else {
      std::string rel = key;
      std::replace(rel.begin(), rel.end(), '\\', '/');
      std::filesystem::path p(rel);
      if (p.is_relative()) p = path.parent_path() / p;
      std::error_code ec;
      if (!std::filesystem::exists(p, ec))
        return core::fail("{}: {}: material {}: texture '{}' not found", kFn, file, materialIndex, key);
      auto img = readImage(p);
      if (!img) return core::fail("{}: {}: material {}: {}", kFn, file, materialIndex, img.message());
      tex.name = p.filename().string();
      tex.image = std::move(img).value();
    }
    if (tex.image.channels == 1) {
      core::ImageU8 rgb(tex.image.width, tex.image.height, 3);
      for (std::size_t i = 0; i < tex.image.pixelCount(); ++i)
        rgb.data[3 * i] = rgb.data[3 * i + 1] = rgb.data[3 * i + 2] = tex.image.data[i];
      tex.image = std::move(rgb);
    }
    textureCache.emplace(key, tex);
    return tex;
  }

  core::Result<core::Material> material(unsigned index, core::Mesh& mesh, std::map<std::string, int>& texIndex) {
    const aiMaterial* m = scene->mMaterials[index];
    core::Material out;
    aiString name;
    if (m->Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
    aiColor4D base;
    aiColor3D diffuse;
    if (m->Get(AI_MATKEY_BASE_COLOR, base) == AI_SUCCESS) {
      out.baseColor = glm::vec4(base.r, base.g, base.b, base.a);
    } else if (m->Get(AI_MATKEY_COLOR_DIFFUSE, diffuse) == AI_SUCCESS) {
      out.baseColor = glm::vec4(diffuse.r, diffuse.g, diffuse.b, 1.0f);
    }
    float opacity = 1.0f;
    if (m->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS) out.baseColor.a = std::clamp(opacity, 0.0f, 1.0f);
    float f;
    if (m->Get(AI_MATKEY_METALLIC_FACTOR, f) == AI_SUCCESS) out.metallic = f;
    if (m->Get(AI_MATKEY_ROUGHNESS_FACTOR, f) == AI_SUCCESS) out.roughness = f;
    int twoSided = 0;
    if (m->Get(AI_MATKEY_TWOSIDED, twoSided) == AI_SUCCESS) out.doubleSided = twoSided != 0;
    aiString texPath;
    const bool hasTex = m->GetTexture(aiTextureType_DIFFUSE, 0, &texPath) == AI_SUCCESS ||
                        m->GetTexture(aiTextureType_BASE_COLOR, 0, &texPath) == AI_SUCCESS;
    if (hasTex && texPath.length > 0) {
      auto it = texIndex.find(texPath.C_Str());
      if (it == texIndex.end()) {
        auto tex = texture(texPath, index);
        if (!tex) return tex.error();
        it = texIndex.emplace(texPath.C_Str(), static_cast<int>(mesh.textures.size())).first;
        mesh.textures.push_back(std::move(tex).value());
      }
      out.baseColorTexture = it->second;
    }
    return out;
  }

  core::Result<core::Mesh> mesh(const std::vector<unsigned>& meshIndices, const std::string& nodeName) {
    core::Mesh out;
    out.name = nodeName;
    bool anyN = false, anyUv = false, anyCol = false;
    for (unsigned mi : meshIndices) {
      const aiMesh* m = scene->mMeshes[mi];
      anyN |= m->HasNormals();
      anyUv |= m->HasTextureCoords(0);
      anyCol |= m->HasVertexColors(0);
    }
    std::map<unsigned, int> materialMap;
    std::map<std::string, int> texIndex;
    for (unsigned mi : meshIndices) {
      const aiMesh* m = scene->mMeshes[mi];
      if (meshIndices.size() == 1 && m->mName.length) out.name = m->mName.C_Str();
      const auto base = static_cast<std::uint32_t>(out.positions.size());
      for (unsigned v = 0; v < m->mNumVertices; ++v) {
        out.positions.emplace_back(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
        if (anyN)
          out.normals.push_back(m->HasNormals() ? glm::vec3(m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z)
                                                : glm::vec3(0, 0, 1));
        if (anyUv)
          out.uvs.push_back(m->HasTextureCoords(0)
                                ? glm::vec2(m->mTextureCoords[0][v].x, m->mTextureCoords[0][v].y)
                                : glm::vec2(0.0f));
        if (anyCol) {
          glm::u8vec4 c(255);
          if (m->HasVertexColors(0)) {
            const aiColor4D& a = m->mColors[0][v];
            const float ch[4] = {a.r, a.g, a.b, a.a};
            for (int k = 0; k < 4; ++k)
              c[k] = static_cast<std::uint8_t>(std::lround(std::clamp(ch[k], 0.0f, 1.0f) * 255.0f));
          }
          out.colors.push_back(c);
        }
      }
      core::Submesh sub;
      sub.firstIndex = static_cast<std::uint32_t>(out.indices.size());
      for (unsigned fi = 0; fi < m->mNumFaces; ++fi) {
        const aiFace& face = m->mFaces[fi];
        if (face.mNumIndices != 3) continue;  // points/lines left over after triangulation
        for (int k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= m->mNumVertices)
            return core::fail("{}: {}: mesh {} face {} refers to vertex {} of {}", kFn, file, mi, fi,
                              face.mIndices[k], m->mNumVertices);
          out.indices.push_back(base + face.mIndices[k]);
        }
      }
      sub.indexCount = static_cast<std::uint32_t>(out.indices.size()) - sub.firstIndex;
      if (m->mMaterialIndex < scene->mNumMaterials) {
        auto it = materialMap.find(m->mMaterialIndex);
        if (it == materialMap.end()) {
          auto mat = material(m->mMaterialIndex, out, texIndex);
          if (!mat) return mat.error();
          it = materialMap.emplace(m->mMaterialIndex, static_cast<int>(out.materials.size())).first;
          out.materials.push_back(std::move(mat).value());
        }
        sub.material = it->second;
      }
      out.submeshes.push_back(sub);
    }
    return out;
  }

  core::Status addNode(const aiNode* n, core::Model& model, std::map<std::vector<unsigned>, int>& meshOf,
                       int depth, int& index) {
    if (depth > 256) return core::fail("{}: {}: node hierarchy deeper than 256 levels", kFn, file);
    index = static_cast<int>(model.nodes.size());
    model.nodes.emplace_back();
    {
      core::Node& node = model.nodes.back();
      node.name = n->mName.C_Str();
      node.local = toGlm(n->mTransformation);
    }
    std::vector<unsigned> meshes;
    for (unsigned i = 0; i < n->mNumMeshes; ++i)
      if (n->mMeshes[i] < scene->mNumMeshes && scene->mMeshes[n->mMeshes[i]]->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)
        meshes.push_back(n->mMeshes[i]);
    if (!meshes.empty()) {
      auto it = meshOf.find(meshes);
      if (it == meshOf.end()) {
        auto m = mesh(meshes, n->mName.C_Str());
        if (!m) return m.error();
        it = meshOf.emplace(meshes, static_cast<int>(model.meshes.size())).first;
        model.meshes.push_back(std::move(m).value());
      }
      model.nodes[index].mesh = it->second;
    }
    for (unsigned c = 0; c < n->mNumChildren; ++c) {
      int child = -1;
      if (auto s = addNode(n->mChildren[c], model, meshOf, depth + 1, child); !s) return s;
      model.nodes[index].children.push_back(child);
    }
    return {};
  }
};

}  // namespace

core::Result<core::Model> readMesh(const std::filesystem::path& path) {
  const std::string ext = detail::lowerExtension(path);
  if (ext == ".gltf" || ext == ".glb") return readGltf(path);
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return core::fail("{}: {}: file not found", kFn, file);
  Assimp::Importer importer;
  // Points and lines are dropped: the engine draws triangles only.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = nullptr;
  try {
    scene = importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                 aiProcess_GenSmoothNormals | aiProcess_SortByPType |
                                                 aiProcess_ValidateDataStructure | aiProcess_FlipUVs);
  } catch (const std::exception& e) {
    return core::fail("{}: {}: {}", kFn, file, e.what());
  }
  if (!scene) return core::fail("{}: {}: {}", kFn, file, importer.GetErrorString());
  if (!scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    return core::fail("{}: {}: incomplete scene ({})", kFn, file,
                      *importer.GetErrorString() ? importer.GetErrorString() : "no root node");
  Importer imp{scene, path, file, {}};
  core::Model model;
  std::map<std::vector<unsigned>, int> meshOf;
  int root = -1;
  if (auto s = imp.addNode(scene->mRootNode, model, meshOf, 0, root); !s) return s.error();
  model.roots.push_back(root);
  if (model.triangleCount() == 0) return core::fail("{}: {}: file has no triangles", kFn, file);
  if (auto s = model.validate(); !s) return core::fail("{}: {}: {}", kFn, file, s.message());
  return model;
}

}  // namespace bsvr::io
