// glTF writing, done directly with nlohmann::json: tinygltf's writer writes its side files (.bin,
// images) itself, which would defeat the write-to-temporary-then-rename rule for multi-file output.
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <limits>

#include "AtomicFile.h"
#include "FileBytes.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"

#include "GltfAxes.h"

namespace bsvr::io {
namespace {

using nlohmann::json;
constexpr std::string_view kFn = "io::writeGltf()";
constexpr int kFloat = 5126, kUByte = 5121, kUInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

class BinBuilder {
 public:
  // Appends a 4-byte aligned bufferView; returns its index.
  int addView(const void* data, std::size_t size, int target, json& views) {
    align();
    json v = {{"buffer", 0}, {"byteOffset", m_bytes.size()}, {"byteLength", size}};
    if (target) v["target"] = target;
    const auto* p = static_cast<const std::uint8_t*>(data);
    m_bytes.insert(m_bytes.end(), p, p + size);
    views.push_back(std::move(v));
    return static_cast<int>(views.size()) - 1;
  }
  void align() {
    while (m_bytes.size() % 4) m_bytes.push_back(0);
  }
  std::vector<std::uint8_t>& bytes() { return m_bytes; }

 private:
  std::vector<std::uint8_t> m_bytes;
};

bool isIdentity(const glm::mat4& m) { return m == glm::mat4(1.0f); }

std::string sanitizeFileStem(std::string name) {
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  if (name.size() > 4 && name.compare(name.size() - 4, 4, ".png") == 0) name.resize(name.size() - 4);
  return name;
}

}  // namespace

core::Status writeGltf(const core::Model& model, const std::filesystem::path& path) {
  const std::string file = path.string();
  const std::string ext = detail::lowerExtension(path);
  if (ext != ".glb" && ext != ".gltf")
    return core::fail("{}: {}: unknown extension '{}' (need .gltf or .glb)", kFn, file, ext);
  const bool binary = ext == ".glb";
  if (auto s = model.validate(); !s) return core::fail("{}: {}: invalid model: {}", kFn, file, s.message());

  json doc;
  doc["asset"] = {{"version", "2.0"}, {"generator", "bsvr"}};
  json views = json::array(), accessors = json::array(), meshes = json::array(), materials = json::array(),
       textures = json::array(), images = json::array(), nodes = json::array();
  BinBuilder bin;
  std::vector<std::pair<std::filesystem::path, std::vector<std::uint8_t>>> sideImages;
  std::vector<std::string> usedImageNames;

  const auto addAccessor = [&](int view, std::size_t byteOffset, int componentType, std::size_t count,
                               const char* type, bool normalized = false) {
    json a = {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (byteOffset) a["byteOffset"] = byteOffset;
    if (normalized) a["normalized"] = true;
    accessors.push_back(std::move(a));
    return static_cast<int>(accessors.size()) - 1;
  };

  for (std::size_t mi = 0; mi < model.meshes.size(); ++mi) {
    const core::Mesh& mesh = model.meshes[mi];
    const int materialBase = static_cast<int>(materials.size());
    const int textureBase = static_cast<int>(textures.size());
    for (std::size_t ti = 0; ti < mesh.textures.size(); ++ti) {
      const core::Texture& tex = mesh.textures[ti];
      auto png = encodePng(tex.image);
      if (!png) return core::fail("{}: {}: mesh {} texture {} '{}': {}", kFn, file, mi, ti, tex.name, png.message());
      json img;
      if (!tex.name.empty()) img["name"] = tex.name;
      if (binary) {
        img["bufferView"] = bin.addView(png->data(), png->size(), 0, views);
        img["mimeType"] = "image/png";
      } else {
        std::string stem = tex.name.empty() ? "" : sanitizeFileStem(tex.name);
        if (stem.empty()) stem = path.stem().string() + "_tex" + std::to_string(images.size());
        std::string name = stem + ".png";
        for (int k = 1; std::find(usedImageNames.begin(), usedImageNames.end(), name) != usedImageNames.end(); ++k)
          name = stem + "_" + std::to_string(k) + ".png";
        usedImageNames.push_back(name);
        img["uri"] = name;
        sideImages.emplace_back(path.parent_path() / name, std::move(png).value());
      }
      images.push_back(std::move(img));
      textures.push_back({{"sampler", 0}, {"source", static_cast<int>(images.size()) - 1}});
    }
    for (const core::Material& mat : mesh.materials) {
      json pbr = {{"baseColorFactor", {mat.baseColor.r, mat.baseColor.g, mat.baseColor.b, mat.baseColor.a}},
                  {"metallicFactor", mat.metallic},
                  {"roughnessFactor", mat.roughness}};
      if (mat.baseColorTexture >= 0) pbr["baseColorTexture"] = {{"index", textureBase + mat.baseColorTexture}};
      json m = {{"pbrMetallicRoughness", std::move(pbr)}};
      if (!mat.name.empty()) m["name"] = mat.name;
      if (mat.doubleSided) m["doubleSided"] = true;
      materials.push_back(std::move(m));
    }

    json attributes = json::object();
    const std::size_t n = mesh.positions.size();
    if (n > 0) {
      glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
      for (const auto& p : mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
      }
      const int view = bin.addView(mesh.positions.data(), n * sizeof(glm::vec3), kArrayBuffer, views);
      const int a = addAccessor(view, 0, kFloat, n, "VEC3");
      accessors[a]["min"] = {lo.x, lo.y, lo.z};
      accessors[a]["max"] = {hi.x, hi.y, hi.z};
      attributes["POSITION"] = a;
      if (!mesh.normals.empty())
        attributes["NORMAL"] = addAccessor(
            bin.addView(mesh.normals.data(), n * sizeof(glm::vec3), kArrayBuffer, views), 0, kFloat, n, "VEC3");
      if (!mesh.uvs.empty())
        attributes["TEXCOORD_0"] = addAccessor(
            bin.addView(mesh.uvs.data(), n * sizeof(glm::vec2), kArrayBuffer, views), 0, kFloat, n, "VEC2");
      if (!mesh.colors.empty())
        attributes["COLOR_0"] = addAccessor(
            bin.addView(mesh.colors.data(), n * sizeof(glm::u8vec4), kArrayBuffer, views), 0, kUByte, n, "VEC4",
            true);
    }
    json primitives = json::array();
    std::vector<core::Submesh> subs = mesh.submeshes;
    if (subs.empty() && !mesh.indices.empty())
      subs.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), mesh.materials.empty() ? -1 : 0});
    if (!subs.empty() && n > 0) {
      const int indexView = bin.addView(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t),
                                        kElementArrayBuffer, views);
      for (const core::Submesh& s : subs) {
        json prim = {{"attributes", attributes}, {"mode", 4}};
        prim["indices"] = addAccessor(indexView, std::size_t(s.firstIndex) * 4, kUInt, s.indexCount, "SCALAR");
        if (s.material >= 0) prim["material"] = materialBase + s.material;
        primitives.push_back(std::move(prim));
      }
    }
    if (primitives.empty())
      return core::fail("{}: {}: mesh {} '{}' has no triangles (glTF meshes need at least one primitive)", kFn,
                        file, mi, mesh.name);
    json m = {{"primitives", std::move(primitives)}};
    if (!mesh.name.empty()) m["name"] = mesh.name;
    meshes.push_back(std::move(m));
  }

  std::vector<char> isRoot(model.nodes.size(), 0);
  for (int r : model.roots)
    if (r >= 0 && r < static_cast<int>(model.nodes.size())) isRoot[r] = 1;
  for (std::size_t ni = 0; ni < model.nodes.size(); ++ni) {
    const core::Node& node = model.nodes[ni];
    const glm::mat4 local = isRoot[ni] ? detail::yUpFromZUp() * node.local : node.local;
    json n = json::object();
    if (!node.name.empty()) n["name"] = node.name;
    if (node.mesh >= 0) n["mesh"] = node.mesh;
    if (!node.children.empty()) n["children"] = node.children;
    if (!isIdentity(local)) {
      json m = json::array();
      for (int i = 0; i < 16; ++i) m.push_back(glm::value_ptr(local)[i]);
      n["matrix"] = std::move(m);
    }
    if (!node.extrasJson.empty()) {
      auto extras = json::parse(node.extrasJson, nullptr, false);
      if (extras.is_discarded())
        return core::fail("{}: {}: node {} '{}': extrasJson is not valid JSON", kFn, file, ni, node.name);
      n["extras"] = std::move(extras);
    }
    nodes.push_back(std::move(n));
  }

  bin.align();
  const std::size_t binSize = bin.bytes().size();
  if (binSize > 0) {
    json buffer = {{"byteLength", binSize}};
    if (!binary) buffer["uri"] = path.stem().string() + ".bin";
    doc["buffers"] = json::array({std::move(buffer)});
  }
  if (!views.empty()) doc["bufferViews"] = std::move(views);
  if (!accessors.empty()) doc["accessors"] = std::move(accessors);
  if (!meshes.empty()) doc["meshes"] = std::move(meshes);
  if (!materials.empty()) doc["materials"] = std::move(materials);
  if (!textures.empty()) {
    doc["textures"] = std::move(textures);
    doc["images"] = std::move(images);
    doc["samplers"] = json::array({{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
  }
  if (!nodes.empty()) doc["nodes"] = std::move(nodes);
  doc["scenes"] = json::array({{{"nodes", model.roots}}});
  doc["scene"] = 0;

  std::string text;
  try {
    text = binary ? doc.dump() : doc.dump(2);
  } catch (const json::exception& e) {  // e.g. invalid UTF-8 in a name
    return core::fail("{}: {}: cannot serialise JSON: {}", kFn, file, e.what());
  }

  detail::AtomicFileSet out(kFn);
  if (binary) {
    while (text.size() % 4) text.push_back(' ');
    std::vector<std::uint8_t> glb;
    const auto put32 = [&](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) glb.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    const std::size_t total = 12 + 8 + text.size() + (binSize ? 8 + binSize : 0);
    if (total > std::numeric_limits<std::uint32_t>::max())
      return core::fail("{}: {}: model too large for GLB ({} bytes, limit 4 GiB)", kFn, file, total);
    glb.reserve(total);
    glb.insert(glb.end(), {'g', 'l', 'T', 'F'});
    put32(2);
    put32(static_cast<std::uint32_t>(total));
    put32(static_cast<std::uint32_t>(text.size()));
    glb.insert(glb.end(), {'J', 'S', 'O', 'N'});
    glb.insert(glb.end(), text.begin(), text.end());
    if (binSize) {
      put32(static_cast<std::uint32_t>(binSize));
      glb.insert(glb.end(), {'B', 'I', 'N', 0});
      glb.insert(glb.end(), bin.bytes().begin(), bin.bytes().end());
    }
    if (auto s = out.add(path, glb.data(), glb.size()); !s) return s;
  } else {
    if (binSize)
      if (auto s = out.add(path.parent_path() / (path.stem().string() + ".bin"), bin.bytes().data(), binSize); !s)
        return s;
    for (const auto& [imgPath, bytes] : sideImages)
      if (auto s = out.add(imgPath, bytes.data(), bytes.size()); !s) return s;
    if (auto s = out.add(path, text.data(), text.size()); !s) return s;
  }
  return out.commit();
}

}  // namespace bsvr::io
