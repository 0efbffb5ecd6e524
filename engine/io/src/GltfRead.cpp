// glTF reading: tinygltf parses the JSON/GLB container and resolves URIs; everything the engine uses
// (accessor ranges, primitive modes, materials, nodes) is checked here, so that a broken file gives
// one message naming the file and the offending object instead of undefined reads.
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>
#include <tuple>

#include "FileBytes.h"
#include "TinyGltf.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"

#include "GltfAxes.h"

namespace bsvr::io {
namespace {

constexpr std::string_view kFn = "io::readGltf()";

struct LoadContext {
  std::string file;  // for messages
  std::string firstImageError;
};

// tinygltf image callback: decode through OpenCV so a broken texture names itself.
bool loadImageCallback(tinygltf::Image* image, const int index, std::string* err, std::string* /*warn*/,
                       int, int, const unsigned char* bytes, int size, void* user) {
  auto* ctx = static_cast<LoadContext*>(user);
  const std::vector<std::uint8_t> data(bytes, bytes + size);
  const std::string label = image->uri.empty() || image->uri.rfind("data:", 0) == 0 ? image->name : image->uri;
  auto decoded = decodeImage(data, fmt::format("texture image {} '{}'", index, label));
  if (!decoded) {
    const std::string msg = fmt::format("texture image {} '{}' cannot be decoded ({} bytes, corrupt or "
                                        "unsupported format)",
                                        index, label, size);
    if (ctx->firstImageError.empty()) ctx->firstImageError = msg;
    if (err) *err += msg + "\n";
    return false;
  }
  core::ImageU8 img = std::move(decoded).value();
  if (img.channels == 1) {  // core textures are RGB or RGBA
    core::ImageU8 rgb(img.width, img.height, 3);
    for (std::size_t i = 0; i < img.pixelCount(); ++i)
      rgb.data[3 * i] = rgb.data[3 * i + 1] = rgb.data[3 * i + 2] = img.data[i];
    img = std::move(rgb);
  }
  image->width = img.width;
  image->height = img.height;
  image->component = img.channels;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image = std::move(img.data);
  return true;
}

std::string trimLines(const std::string& s) {
  std::string out;
  std::size_t start = 0;
  while (start < s.size()) {
    std::size_t end = s.find('\n', start);
    if (end == std::string::npos) end = s.size();
    std::string line = s.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out += (out.empty() ? "" : "; ") + line;
    start = end + 1;
  }
  return out;
}

std::uint32_t readU32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// The container checks tinygltf does only partly, with messages that say what is wrong.
core::Status checkGlbContainer(const std::vector<std::uint8_t>& b, const std::string& file) {
  if (b.size() < 12)
    return core::fail("{}: {}: truncated GLB: file has {} bytes, the header alone needs 12", kFn, file, b.size());
  if (std::memcmp(b.data(), "glTF", 4) != 0) {
    std::string magic;
    for (int i = 0; i < 4; ++i) magic += std::isprint(b[i]) ? char(b[i]) : '?';
    return core::fail("{}: {}: not a binary glTF file (magic '{}', expected 'glTF')", kFn, file, magic);
  }
  const std::uint32_t version = readU32(b.data() + 4);
  if (version != 2) return core::fail("{}: {}: GLB version {} is not supported (need 2)", kFn, file, version);
  const std::uint32_t length = readU32(b.data() + 8);
  if (length > b.size())
    return core::fail("{}: {}: truncated GLB: header says {} bytes, file has {}", kFn, file, length, b.size());
  if (length < 20) return core::fail("{}: {}: truncated GLB: no JSON chunk", kFn, file);
  const std::uint32_t jsonLength = readU32(b.data() + 12);
  if (std::memcmp(b.data() + 16, "JSON", 4) != 0)
    return core::fail("{}: {}: first GLB chunk is not JSON", kFn, file);
  if (std::uint64_t(20) + jsonLength > length)
    return core::fail("{}: {}: truncated GLB: JSON chunk of {} bytes ends past the end of the file ({} bytes)",
                      kFn, file, jsonLength, length);
  std::uint64_t offset = 20 + std::uint64_t(jsonLength);
  offset = (offset + 3) & ~std::uint64_t(3);
  if (offset + 8 <= length) {
    const std::uint32_t binLength = readU32(b.data() + offset);
    if (offset + 8 + binLength > length)
      return core::fail("{}: {}: truncated GLB: BIN chunk of {} bytes ends past the end of the file ({} bytes)",
                        kFn, file, binLength, length);
  }
  return {};
}

// Reads accessor data, checking every index and byte range against the file.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const std::string& file) : m_model(model), m_file(file) {}

  // Float data with `components` values per element; normalized integer types are mapped to 0..1 / -1..1.
  core::Status readFloats(int accessorIndex, int components, std::vector<float>& out, std::string_view what) {
    const tinygltf::Accessor* acc = nullptr;
    const std::uint8_t* base = nullptr;
    std::size_t stride = 0;
    if (auto s = locate(accessorIndex, components, what, acc, base, stride); !s) return s;
    out.assign(acc->count * components, 0.0f);
    if (!base) return {};
    const int ct = acc->componentType;
    for (std::size_t i = 0; i < acc->count; ++i) {
      const std::uint8_t* p = base + i * stride;
      for (int c = 0; c < components; ++c) out[i * components + c] = component(p, ct, c, acc->normalized);
    }
    return {};
  }

  core::Status readIndices(int accessorIndex, std::vector<std::uint32_t>& out, std::size_t vertexCount) {
    const tinygltf::Accessor* acc = nullptr;
    const std::uint8_t* base = nullptr;
    std::size_t stride = 0;
    if (auto s = locate(accessorIndex, 1, "indices", acc, base, stride); !s) return s;
    const int ct = acc->componentType;
    if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return core::fail("{}: {}: accessor {} (indices) has component type {}, need an unsigned integer type",
                        kFn, m_file, accessorIndex, ct);
    out.resize(acc->count);
    for (std::size_t i = 0; i < acc->count; ++i) {
      const std::uint8_t* p = base ? base + i * stride : nullptr;
      std::uint32_t v = 0;
      if (p) {
        if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) v = *p;
        else if (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) { std::uint16_t x; std::memcpy(&x, p, 2); v = x; }
        else std::memcpy(&v, p, 4);
      }
      if (v >= vertexCount)
        return core::fail("{}: {}: accessor {} (indices): index {} at position {} is out of range ({} vertices)",
                          kFn, m_file, accessorIndex, v, i, vertexCount);
      out[i] = v;
    }
    return {};
  }

  std::size_t count(int accessorIndex) const { return m_model.accessors[accessorIndex].count; }

 private:
  static int componentSize(int ct) {
    switch (ct) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
      default: return 0;
    }
  }

  static float component(const std::uint8_t* p, int ct, int c, bool normalized) {
    switch (ct) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p + 4 * c, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: { const float v = p[c]; return normalized ? v / 255.0f : v; }
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const float v = static_cast<std::int8_t>(p[c]);
        return normalized ? std::max(v / 127.0f, -1.0f) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v; std::memcpy(&v, p + 2 * c, 2);
        return normalized ? v / 65535.0f : float(v);
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v; std::memcpy(&v, p + 2 * c, 2);
        return normalized ? std::max(v / 32767.0f, -1.0f) : float(v);
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t v; std::memcpy(&v, p + 4 * c, 4); return float(v); }
      case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t v; std::memcpy(&v, p + 4 * c, 4); return float(v); }
      default: return 0.0f;
    }
  }

  core::Status locate(int index, int components, std::string_view what, const tinygltf::Accessor*& acc,
                      const std::uint8_t*& base, std::size_t& stride) {
    if (index < 0 || index >= static_cast<int>(m_model.accessors.size()))
      return core::fail("{}: {}: {} refers to accessor {}, but the file has {} accessors", kFn, m_file, what,
                        index, m_model.accessors.size());
    acc = &m_model.accessors[index];
    if (acc->sparse.isSparse)
      return core::fail("{}: {}: accessor {} ({}) is sparse, which is not supported", kFn, m_file, index, what);
    const int cs = componentSize(acc->componentType);
    if (cs == 0)
      return core::fail("{}: {}: accessor {} ({}) has unknown component type {}", kFn, m_file, index, what,
                        acc->componentType);
    const int typeComponents = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc->type));
    if (typeComponents != components)
      return core::fail("{}: {}: accessor {} ({}) has {} components per element, expected {}", kFn, m_file,
                        index, what, typeComponents, components);
    const std::size_t elemSize = static_cast<std::size_t>(cs) * components;
    if (acc->bufferView < 0) {  // spec: no bufferView means all zeros
      if (acc->count > (std::size_t(1) << 26))
        return core::fail("{}: {}: accessor {} ({}) has no bufferView and an implausible count {}", kFn, m_file,
                          index, what, acc->count);
      base = nullptr;
      stride = elemSize;
      return {};
    }
    if (acc->bufferView >= static_cast<int>(m_model.bufferViews.size()))
      return core::fail("{}: {}: accessor {} ({}) refers to bufferView {}, but the file has {}", kFn, m_file,
                        index, what, acc->bufferView, m_model.bufferViews.size());
    const tinygltf::BufferView& view = m_model.bufferViews[acc->bufferView];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(m_model.buffers.size()))
      return core::fail("{}: {}: bufferView {} refers to buffer {}, but the file has {}", kFn, m_file,
                        acc->bufferView, view.buffer, m_model.buffers.size());
    const tinygltf::Buffer& buffer = m_model.buffers[view.buffer];
    if (view.byteLength > buffer.data.size() || view.byteOffset > buffer.data.size() - view.byteLength)
      return core::fail("{}: {}: bufferView {} (bytes {}..{}) is out of range of buffer {} ({} bytes)", kFn,
                        m_file, acc->bufferView, view.byteOffset, view.byteOffset + view.byteLength, view.buffer,
                        buffer.data.size());
    stride = view.byteStride ? view.byteStride : elemSize;
    if (acc->count > view.byteLength || acc->byteOffset > view.byteLength)  // also keeps the sum below from overflowing
      return core::fail("{}: {}: accessor {} ({}) is out of range: {} elements from byte {}, bufferView {} has {} "
                        "bytes",
                        kFn, m_file, index, what, acc->count, acc->byteOffset, acc->bufferView, view.byteLength);
    if (acc->count > 0 && acc->byteOffset + (acc->count - 1) * stride + elemSize > view.byteLength)
      return core::fail("{}: {}: accessor {} ({}) is out of range: {} elements from byte {} with stride {} need "
                        "{} bytes, bufferView {} has {}",
                        kFn, m_file, index, what, acc->count, acc->byteOffset, stride,
                        acc->byteOffset + (acc->count - 1) * stride + elemSize, acc->bufferView, view.byteLength);
    base = buffer.data.data() + view.byteOffset + acc->byteOffset;
    return {};
  }

  const tinygltf::Model& m_model;
  const std::string& m_file;
};

// Triangle list from any triangle mode (strips and fans converted with consistent winding).
std::vector<std::uint32_t> toTriangleList(const std::vector<std::uint32_t>& idx, int mode) {
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    std::vector<std::uint32_t> out(idx.begin(), idx.begin() + (idx.size() / 3) * 3);
    return out;
  }
  std::vector<std::uint32_t> out;
  if (idx.size() < 3) return out;
  out.reserve((idx.size() - 2) * 3);
  for (std::size_t i = 2; i < idx.size(); ++i) {
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      if (i % 2 == 0) out.insert(out.end(), {idx[i - 2], idx[i - 1], idx[i]});
      else out.insert(out.end(), {idx[i - 1], idx[i - 2], idx[i]});
    } else {  // fan
      out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
    }
  }
  return out;
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

int attribute(const tinygltf::Primitive& p, const char* name) {
  const auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

struct Converter {
  const tinygltf::Model& gm;
  std::string file;
  AccessorReader reader;
  bool warnedSkin = false;

  Converter(const tinygltf::Model& m, std::string f) : gm(m), file(std::move(f)), reader(gm, file) {}

  core::Result<core::Texture> texture(int textureIndex) {
    if (textureIndex < 0 || textureIndex >= static_cast<int>(gm.textures.size()))
      return core::fail("{}: {}: material refers to texture {}, but the file has {}", kFn, file, textureIndex,
                        gm.textures.size());
    const tinygltf::Texture& t = gm.textures[textureIndex];
    if (t.source < 0 || t.source >= static_cast<int>(gm.images.size()))
      return core::fail("{}: {}: texture {} refers to image {}, but the file has {}", kFn, file, textureIndex,
                        t.source, gm.images.size());
    const tinygltf::Image& img = gm.images[t.source];
    if (img.image.empty() || img.width <= 0 || img.height <= 0 || (img.component != 3 && img.component != 4))
      return core::fail("{}: {}: texture image {} '{}' has no pixel data", kFn, file, t.source,
                        img.uri.empty() ? img.name : img.uri);
    core::Texture out;
    out.name = !img.name.empty() ? img.name : t.name;
    out.image = core::ImageU8(img.width, img.height, img.component);
    if (img.image.size() != out.image.data.size())
      return core::fail("{}: {}: texture image {} has {} bytes, expected {}", kFn, file, t.source,
                        img.image.size(), out.image.data.size());
    out.image.data = img.image;
    return out;
  }

  core::Result<core::Mesh> mesh(int meshIndex) {
    const tinygltf::Mesh& src = gm.meshes[meshIndex];
    core::Mesh out;
    out.name = src.name;
    const std::string meshLabel = fmt::format("mesh {} '{}'", meshIndex, src.name);

    struct Part {
      std::vector<float> pos, nrm, uv, col;
      bool hasN = false, hasUv = false, hasCol = false;
      std::uint32_t base = 0;
    };
    std::vector<Part> parts;
    std::map<std::tuple<int, int, int, int>, std::size_t> partOf;  // shared vertex accessors -> part
    struct Prim {
      std::size_t part;
      std::vector<std::uint32_t> tri;
      int material;
    };
    std::vector<Prim> prims;

    for (std::size_t pi = 0; pi < src.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = src.primitives[pi];
      const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        spdlog::warn("{}: {}: {} primitive {} has mode {} (points or lines), skipped", kFn, file, meshLabel, pi,
                     mode);
        continue;
      }
      const int aPos = attribute(p, "POSITION");
      if (aPos < 0)
        return core::fail("{}: {}: {} primitive {} has no POSITION attribute", kFn, file, meshLabel, pi);
      const auto key = std::make_tuple(aPos, attribute(p, "NORMAL"), attribute(p, "TEXCOORD_0"),
                                       attribute(p, "COLOR_0"));
      auto found = partOf.find(key);
      std::size_t partIndex;
      if (found != partOf.end()) {
        partIndex = found->second;
      } else {
        Part part;
        const std::string label = fmt::format("{} primitive {} POSITION", meshLabel, pi);
        if (auto s = reader.readFloats(aPos, 3, part.pos, label); !s) return s.error();
        if (const int a = std::get<1>(key); a >= 0) {
          if (auto s = reader.readFloats(a, 3, part.nrm, fmt::format("{} primitive {} NORMAL", meshLabel, pi)); !s)
            return s.error();
          part.hasN = true;
        }
        if (const int a = std::get<2>(key); a >= 0) {
          if (auto s = reader.readFloats(a, 2, part.uv, fmt::format("{} primitive {} TEXCOORD_0", meshLabel, pi));
              !s)
            return s.error();
          part.hasUv = true;
        }
        if (const int a = std::get<3>(key); a >= 0) {
          const int comps = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(gm.accessors[a].type));
          const int want = comps == 3 ? 3 : 4;
          if (auto s = reader.readFloats(a, want, part.col, fmt::format("{} primitive {} COLOR_0", meshLabel, pi));
              !s)
            return s.error();
          if (want == 3) {  // expand RGB to RGBA
            std::vector<float> rgba;
            rgba.reserve(part.col.size() / 3 * 4);
            for (std::size_t i = 0; i + 2 < part.col.size(); i += 3)
              rgba.insert(rgba.end(), {part.col[i], part.col[i + 1], part.col[i + 2], 1.0f});
            part.col = std::move(rgba);
          }
          part.hasCol = true;
        }
        const std::size_t n = part.pos.size() / 3;
        if ((part.hasN && part.nrm.size() != 3 * n) || (part.hasUv && part.uv.size() != 2 * n) ||
            (part.hasCol && part.col.size() != 4 * n))
          return core::fail("{}: {}: {} primitive {}: attribute counts differ from POSITION count {}", kFn, file,
                            meshLabel, pi, n);
        partIndex = parts.size();
        parts.push_back(std::move(part));
        partOf.emplace(key, partIndex);
      }
      const std::size_t n = parts[partIndex].pos.size() / 3;
      std::vector<std::uint32_t> idx;
      if (p.indices >= 0) {
        if (auto s = reader.readIndices(p.indices, idx, n); !s) return s.error();
      } else {
        idx.resize(n);
        for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
      }
      if (p.material >= static_cast<int>(gm.materials.size()))
        return core::fail("{}: {}: {} primitive {} refers to material {}, but the file has {}", kFn, file,
                          meshLabel, pi, p.material, gm.materials.size());
      prims.push_back({partIndex, toTriangleList(idx, mode), p.material});
    }

    // Normals are always present afterwards: parts without them get smooth normals from their own
    // triangles (the spec asks clients to compute normals when a file has none).
    const bool anyN = true;
    const bool anyUv = std::any_of(parts.begin(), parts.end(), [](const Part& p) { return p.hasUv; });
    const bool anyCol = std::any_of(parts.begin(), parts.end(), [](const Part& p) { return p.hasCol; });
    for (std::size_t k = 0; k < parts.size(); ++k) {
      Part& part = parts[k];
      const std::size_t n = part.pos.size() / 3;
      part.base = static_cast<std::uint32_t>(out.positions.size());
      for (std::size_t i = 0; i < n; ++i) out.positions.emplace_back(part.pos[3 * i], part.pos[3 * i + 1], part.pos[3 * i + 2]);
      if (anyN) {
        if (part.hasN) {
          for (std::size_t i = 0; i < n; ++i) out.normals.emplace_back(part.nrm[3 * i], part.nrm[3 * i + 1], part.nrm[3 * i + 2]);
        } else {  // smooth normals from this part's own triangles
          core::Mesh tmp;
          tmp.positions.assign(out.positions.end() - static_cast<std::ptrdiff_t>(n), out.positions.end());
          for (const Prim& pr : prims)
            if (pr.part == k) tmp.indices.insert(tmp.indices.end(), pr.tri.begin(), pr.tri.end());
          tmp.computeNormals();
          out.normals.insert(out.normals.end(), tmp.normals.begin(), tmp.normals.end());
        }
      }
      if (anyUv) {
        for (std::size_t i = 0; i < n; ++i)
          out.uvs.push_back(part.hasUv ? glm::vec2(part.uv[2 * i], part.uv[2 * i + 1]) : glm::vec2(0.0f));
      }
      if (anyCol) {
        for (std::size_t i = 0; i < n; ++i) {
          glm::u8vec4 c(255);
          if (part.hasCol)
            for (int j = 0; j < 4; ++j)
              c[j] = static_cast<std::uint8_t>(std::lround(std::clamp(part.col[4 * i + j], 0.0f, 1.0f) * 255.0f));
          out.colors.push_back(c);
        }
      }
    }

    // Materials and textures used by this mesh, remapped to mesh-local indices.
    std::map<int, int> materialMap, textureMap;
    for (const Prim& pr : prims) {
      core::Submesh sub;
      sub.firstIndex = static_cast<std::uint32_t>(out.indices.size());
      sub.indexCount = static_cast<std::uint32_t>(pr.tri.size());
      for (std::uint32_t v : pr.tri) out.indices.push_back(v + parts[pr.part].base);
      if (pr.material >= 0) {
        auto it = materialMap.find(pr.material);
        if (it == materialMap.end()) {
          const tinygltf::Material& gmat = gm.materials[pr.material];
          core::Material mat;
          mat.name = gmat.name;
          const auto& pbr = gmat.pbrMetallicRoughness;
          if (pbr.baseColorFactor.size() == 4)
            mat.baseColor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1], pbr.baseColorFactor[2],
                                      pbr.baseColorFactor[3]);
          mat.metallic = static_cast<float>(pbr.metallicFactor);
          mat.roughness = static_cast<float>(pbr.roughnessFactor);
          mat.doubleSided = gmat.doubleSided;
          if (pbr.baseColorTexture.index >= 0) {
            auto tit = textureMap.find(pbr.baseColorTexture.index);
            if (tit == textureMap.end()) {
              auto tex = texture(pbr.baseColorTexture.index);
              if (!tex) return tex.error();
              tit = textureMap.emplace(pbr.baseColorTexture.index, static_cast<int>(out.textures.size())).first;
              out.textures.push_back(std::move(tex).value());
            }
            mat.baseColorTexture = tit->second;
          }
          it = materialMap.emplace(pr.material, static_cast<int>(out.materials.size())).first;
          out.materials.push_back(std::move(mat));
        }
        sub.material = it->second;
      }
      out.submeshes.push_back(sub);
    }
    return out;
  }

  core::Result<glm::mat4> localTransform(const tinygltf::Node& n, int index) {
    if (!n.matrix.empty()) {
      if (n.matrix.size() != 16)
        return core::fail("{}: {}: node {} '{}' has a matrix with {} values, need 16", kFn, file, index, n.name,
                          n.matrix.size());
      glm::mat4 m;
      for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = static_cast<float>(n.matrix[i]);  // column-major both
      return m;
    }
    glm::mat4 m(1.0f);
    if (!n.translation.empty()) {
      if (n.translation.size() != 3)
        return core::fail("{}: {}: node {} '{}' translation has {} values, need 3", kFn, file, index, n.name,
                          n.translation.size());
      m = glm::translate(m, glm::vec3(n.translation[0], n.translation[1], n.translation[2]));
    }
    if (!n.rotation.empty()) {
      if (n.rotation.size() != 4)
        return core::fail("{}: {}: node {} '{}' rotation has {} values, need 4", kFn, file, index, n.name,
                          n.rotation.size());
      // glTF quaternions are x, y, z, w; glm's constructor takes w first.
      const glm::quat q(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                        static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]));
      m = m * glm::mat4_cast(glm::normalize(q));
    }
    if (!n.scale.empty()) {
      if (n.scale.size() != 3)
        return core::fail("{}: {}: node {} '{}' scale has {} values, need 3", kFn, file, index, n.name,
                          n.scale.size());
      m = glm::scale(m, glm::vec3(n.scale[0], n.scale[1], n.scale[2]));
    }
    return m;
  }

  core::Result<core::Model> model() {
    core::Model out;
    for (std::size_t i = 0; i < gm.meshes.size(); ++i) {
      auto m = mesh(static_cast<int>(i));
      if (!m) return m.error();
      out.meshes.push_back(std::move(m).value());
    }
    const int nodeCount = static_cast<int>(gm.nodes.size());
    std::vector<int> parentCount(gm.nodes.size(), 0);
    for (int i = 0; i < nodeCount; ++i) {
      const tinygltf::Node& n = gm.nodes[i];
      core::Node node;
      node.name = n.name;
      auto local = localTransform(n, i);
      if (!local) return local.error();
      node.local = *local;
      if (n.mesh >= static_cast<int>(gm.meshes.size()))
        return core::fail("{}: {}: node {} '{}' refers to mesh {}, but the file has {}", kFn, file, i, n.name,
                          n.mesh, gm.meshes.size());
      node.mesh = n.mesh;
      for (int c : n.children) {
        if (c < 0 || c >= nodeCount || c == i)
          return core::fail("{}: {}: node {} '{}' has invalid child {}", kFn, file, i, n.name, c);
        if (++parentCount[c] > 1)
          return core::fail("{}: {}: node {} has more than one parent (not a tree)", kFn, file, c);
        node.children.push_back(c);
      }
      if (!n.extras_json_string.empty()) {
        const auto j = nlohmann::json::parse(n.extras_json_string, nullptr, false);
        if (j.is_discarded())
          return core::fail("{}: {}: node {} '{}' extras are not valid JSON", kFn, file, i, n.name);
        if (!j.is_null()) node.extrasJson = j.dump();
      }
      if ((n.skin >= 0 || !gm.animations.empty()) && !warnedSkin) {
        spdlog::debug("{}: {}: skins/animations present; loading the static (bind-pose) mesh only", kFn, file);
        warnedSkin = true;
      }
      out.nodes.push_back(std::move(node));
    }
    if (!gm.scenes.empty()) {
      const int scene = gm.defaultScene >= 0 && gm.defaultScene < static_cast<int>(gm.scenes.size())
                            ? gm.defaultScene
                            : 0;
      for (int r : gm.scenes[scene].nodes) {
        if (r < 0 || r >= nodeCount)
          return core::fail("{}: {}: scene {} refers to node {}, but the file has {}", kFn, file, scene, r,
                            nodeCount);
        out.roots.push_back(r);
      }
    } else {
      for (int i = 0; i < nodeCount; ++i)
        if (parentCount[i] == 0) out.roots.push_back(i);
    }
    // A file with meshes but no nodes still shows its meshes.
    if (out.nodes.empty())
      for (std::size_t i = 0; i < out.meshes.size(); ++i) {
        core::Node node;
        node.name = out.meshes[i].name;
        node.mesh = static_cast<int>(i);
        out.roots.push_back(static_cast<int>(out.nodes.size()));
        out.nodes.push_back(std::move(node));
      }
    if (auto s = out.validate(); !s) return core::fail("{}: {}: {}", kFn, file, s.message());
    for (int r : out.roots) out.nodes[r].local = detail::zUpFromYUp() * out.nodes[r].local;
    return out;
  }
};

}  // namespace

core::Result<core::Model> readGltf(const std::filesystem::path& path) {
  const std::string file = path.string();
  auto bytes = detail::readFileBytes(path, kFn);
  if (!bytes) return bytes.error();
  const bool isGlb = bytes->size() >= 4 && std::memcmp(bytes->data(), "glTF", 4) == 0;
  const std::string ext = detail::lowerExtension(path);

  tinygltf::TinyGLTF loader;
  LoadContext ctx{file, {}};
  loader.SetImageLoader(&loadImageCallback, &ctx);
  loader.SetStoreOriginalJSONForExtrasAndExtensions(true);
  tinygltf::Model gm;
  std::string err, warn;
  const std::string baseDir = path.parent_path().string();
  bool ok = false;
  try {
    if (isGlb || ext == ".glb") {
      if (auto s = checkGlbContainer(*bytes, file); !s) return s.error();
      ok = loader.LoadBinaryFromMemory(&gm, &err, &warn, bytes->data(), static_cast<unsigned>(bytes->size()),
                                       baseDir);
    } else {
      ok = loader.LoadASCIIFromString(&gm, &err, &warn, reinterpret_cast<const char*>(bytes->data()),
                                      static_cast<unsigned>(bytes->size()), baseDir);
    }
  } catch (const std::exception& e) {
    return core::fail("{}: {}: {}", kFn, file, e.what());
  }
  if (!ctx.firstImageError.empty()) return core::fail("{}: {}: {}", kFn, file, ctx.firstImageError);
  if (!ok) {
    std::string why = trimLines(err.empty() ? warn : err);
    // tinygltf says "File not found : x.bin" for external buffers; say which kind of file it is.
    if (const auto at = why.find("File not found : "); at != std::string::npos) {
      std::string name = why.substr(at + 17);
      if (const auto end = name.find(';'); end != std::string::npos) name.resize(end);
      why = fmt::format("buffer file '{}' not found", name);
    }
    return core::fail("{}: {}: {}", kFn, file, why);
  }
  if (!warn.empty()) spdlog::debug("{}: {}: tinygltf: {}", kFn, file, trimLines(warn));

  // tinygltf only warns about external images it could not load; a missing texture is an error here.
  for (std::size_t i = 0; i < gm.images.size(); ++i) {
    const tinygltf::Image& img = gm.images[i];
    if (!img.image.empty()) continue;
    if (!img.uri.empty() && img.uri.rfind("data:", 0) != 0) {
      const std::filesystem::path p = path.parent_path() / percentDecode(img.uri);
      std::error_code ec;
      if (!std::filesystem::exists(p, ec))
        return core::fail("{}: {}: texture image {} '{}' not found", kFn, file, i, img.uri);
      return core::fail("{}: {}: texture image {} '{}' could not be read", kFn, file, i, img.uri);
    }
    return core::fail("{}: {}: texture image {} '{}' has no data", kFn, file, i, img.name);
  }
  try {
    Converter conv(gm, file);
    return conv.model();
  } catch (const std::exception& e) {
    return core::fail("{}: {}: {}", kFn, file, e.what());
  }
}

}  // namespace bsvr::io
