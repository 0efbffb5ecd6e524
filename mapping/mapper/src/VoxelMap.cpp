#include "bsvr/mapping/mapper/VoxelMap.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <vector>

namespace bsvr::mapping {

namespace {
constexpr std::uint64_t kBias = 1u << 20;  // 21 bits per axis: +-10 km at 1 cm
constexpr char kMagic[8] = {'B', 'S', 'V', 'X', 'M', 'A', 'P', '1'};

std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
  return (static_cast<std::uint64_t>(x + kBias) & 0x1FFFFF) | ((static_cast<std::uint64_t>(y + kBias) & 0x1FFFFF) << 21) |
         ((static_cast<std::uint64_t>(z + kBias) & 0x1FFFFF) << 42);
}
void unpack(std::uint64_t k, std::int64_t& x, std::int64_t& y, std::int64_t& z) {
  x = static_cast<std::int64_t>(k & 0x1FFFFF) - static_cast<std::int64_t>(kBias);
  y = static_cast<std::int64_t>((k >> 21) & 0x1FFFFF) - static_cast<std::int64_t>(kBias);
  z = static_cast<std::int64_t>((k >> 42) & 0x1FFFFF) - static_cast<std::int64_t>(kBias);
}
}  // namespace

VoxelMap::VoxelMap(const VoxelMapOptions& options) : m_options(options) {}

void VoxelMap::integrate(const DepthFrame& depth, const core::ImageU8& rgb, const core::Pose& pose) {
  const bool colour = rgb.width == depth.width && rgb.height == depth.height && rgb.channels >= 3;
  const glm::dmat3 r = glm::mat3_cast(pose.rotation());
  const glm::dvec3 t = pose.translation();
  const double inv = 1.0 / m_options.voxelSize;
  const int stride = std::max(1, m_options.pixelStride);
  // Neighbouring pixels mostly fall into the same few voxels: a small direct-mapped cache of voxel
  // addresses (stable in an unordered_map) skips most hash-map look-ups. The sums are added in the
  // same order as without it.
  constexpr int kCacheBits = 12;
  struct CacheSlot {
    std::uint64_t key = 0;
    Voxel* voxel = nullptr;
  };
  std::vector<CacheSlot> cache(std::size_t{1} << kCacheBits);
  for (int y = 0; y < depth.height; y += stride)
    for (int x = 0; x < depth.width; x += stride) {
      const std::size_t i = depth.index(x, y);
      if (!depth.usable[i]) continue;
      const glm::dvec3 pc(depth.points[i]);
      if (pc.z > m_options.maxDepth) continue;
      const glm::dvec3 pw = r * pc + t;
      const glm::dvec3 nw = r * glm::dvec3(depth.normals[i]);
      const double fx = std::floor(pw.x * inv), fy = std::floor(pw.y * inv), fz = std::floor(pw.z * inv);
      const std::uint64_t key =
          pack(static_cast<std::int64_t>(fx), static_cast<std::int64_t>(fy), static_cast<std::int64_t>(fz));
      CacheSlot& slot = cache[(key * 0x9E3779B97F4A7C15ULL) >> (64 - kCacheBits)];
      if (slot.voxel == nullptr || slot.key != key) slot = {key, &m_voxels[key]};
      Voxel& v = *slot.voxel;
      const double z2 = std::max(0.25, pc.z * pc.z);
      const float w = static_cast<float>(1.0 / (z2 * z2));
      v.sumW += w;
      v.px += w * static_cast<float>(pw.x * inv - fx);
      v.py += w * static_cast<float>(pw.y * inv - fy);
      v.pz += w * static_cast<float>(pw.z * inv - fz);
      if (colour) {
        v.r += w * rgb.at(x, y, 0);
        v.g += w * rgb.at(x, y, 1);
        v.b += w * rgb.at(x, y, 2);
      }
      v.nx += w * static_cast<float>(nw.x);
      v.ny += w * static_cast<float>(nw.y);
      v.nz += w * static_cast<float>(nw.z);
      ++v.count;
    }
}

core::PointCloud VoxelMap::extract() const {
  std::vector<std::uint64_t> keys;
  keys.reserve(m_voxels.size());
  for (const auto& [k, v] : m_voxels)
    if (v.count >= static_cast<std::uint32_t>(std::max(1, m_options.minObservations)) && v.sumW > 0) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  core::PointCloud cloud;
  cloud.reserve(keys.size(), true, true);
  for (std::uint64_t k : keys) {
    const Voxel& v = m_voxels.at(k);
    std::int64_t x, y, z;
    unpack(k, x, y, z);
    const double s = m_options.voxelSize;
    cloud.positions.emplace_back(static_cast<float>((x + v.px / v.sumW) * s), static_cast<float>((y + v.py / v.sumW) * s),
                                 static_cast<float>((z + v.pz / v.sumW) * s));
    auto c = [&](float sum) { return static_cast<std::uint8_t>(std::clamp(std::lround(sum / v.sumW), 0L, 255L)); };
    cloud.colors.emplace_back(c(v.r), c(v.g), c(v.b));
    glm::vec3 n(v.nx, v.ny, v.nz);
    const float len = glm::length(n);
    cloud.normals.push_back(len > 1e-6f ? n / len : glm::vec3(0, 0, 1));
  }
  return cloud;
}

core::Status VoxelMap::save(const std::filesystem::path& path) const {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) return core::fail("mapping::VoxelMap::save(): {}: cannot open for writing", tmp.string());
    out.write(kMagic, sizeof(kMagic));
    const double size = m_options.voxelSize;
    out.write(reinterpret_cast<const char*>(&size), sizeof(size));
    const std::uint64_t n = m_voxels.size();
    out.write(reinterpret_cast<const char*>(&n), sizeof(n));
    std::vector<std::uint64_t> keys;
    keys.reserve(n);
    for (const auto& [k, v] : m_voxels) keys.push_back(k);
    std::sort(keys.begin(), keys.end());
    for (std::uint64_t k : keys) {
      out.write(reinterpret_cast<const char*>(&k), sizeof(k));
      out.write(reinterpret_cast<const char*>(&m_voxels.at(k)), sizeof(Voxel));
    }
    if (!out) return core::fail("mapping::VoxelMap::save(): {}: write failed (disk full?)", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return core::fail("mapping::VoxelMap::save(): {}: {}", path.string(), ec.message());
  return {};
}

core::Status VoxelMap::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail("mapping::VoxelMap::load(): {}: cannot open", path.string());
  char magic[8];
  double size = 0;
  std::uint64_t n = 0;
  in.read(magic, sizeof(magic));
  in.read(reinterpret_cast<char*>(&size), sizeof(size));
  in.read(reinterpret_cast<char*>(&n), sizeof(n));
  if (!in || std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    return core::fail("mapping::VoxelMap::load(): {}: not a bsvr voxel map checkpoint", path.string());
  if (size != m_options.voxelSize)
    return core::fail("mapping::VoxelMap::load(): {}: voxel size {} m, this map uses {} m", path.string(), size,
                      m_options.voxelSize);
  std::unordered_map<std::uint64_t, Voxel> voxels;
  voxels.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t k;
    Voxel v;
    in.read(reinterpret_cast<char*>(&k), sizeof(k));
    in.read(reinterpret_cast<char*>(&v), sizeof(Voxel));
    if (!in) return core::fail("mapping::VoxelMap::load(): {}: truncated at voxel {} of {}", path.string(), i, n);
    voxels.emplace(k, v);
  }
  m_voxels = std::move(voxels);
  return {};
}

}  // namespace bsvr::mapping
