#include "bsvr/mapping/mapper/VoxelMap.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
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

namespace {
std::size_t slotOf(std::uint64_t key, std::size_t mask) {
  return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 20) & mask;
}
}  // namespace

void VoxelMap::rehash(std::size_t slots) {
  m_slots.assign(slots, Slot{});
  const std::size_t mask = slots - 1;
  for (std::size_t i = 0; i < m_keys.size(); ++i) {
    std::size_t s = slotOf(m_keys[i], mask);
    while (m_slots[s].key != kEmpty) s = (s + 1) & mask;
    m_slots[s] = {m_keys[i], static_cast<std::uint32_t>(i)};
  }
}

std::uint32_t VoxelMap::findOrAdd(std::uint64_t key) {
  if (2 * (m_voxels.size() + 1) > m_slots.size()) rehash(std::max<std::size_t>(1u << 16, 2 * m_slots.size()));
  const std::size_t mask = m_slots.size() - 1;
  std::size_t s = slotOf(key, mask);
  while (true) {
    Slot& slot = m_slots[s];
    if (slot.key == key) return slot.index;
    if (slot.key == kEmpty) {
      slot = {key, static_cast<std::uint32_t>(m_voxels.size())};
      m_voxels.emplace_back();
      m_keys.push_back(key);
      return slot.index;
    }
    s = (s + 1) & mask;
  }
}

std::optional<std::uint32_t> VoxelMap::find(std::uint64_t key) const {
  if (m_slots.empty()) return std::nullopt;
  const std::size_t mask = m_slots.size() - 1;
  for (std::size_t s = slotOf(key, mask);; s = (s + 1) & mask) {
    if (m_slots[s].key == key) return m_slots[s].index;
    if (m_slots[s].key == kEmpty) return std::nullopt;
  }
}

void VoxelMap::integrate(const DepthFrame& depth, const core::ImageU8& rgb, const core::Pose& pose) {
  const bool colour = rgb.width == depth.width && rgb.height == depth.height && rgb.channels >= 3;
  const glm::dmat3 r = glm::mat3_cast(pose.rotation());
  const glm::dvec3 t = pose.translation();
  const double inv = 1.0 / m_options.voxelSize;
  const int stride = std::max(1, m_options.pixelStride);
  // First the frame's contributions with their voxel keys, then the sums: every point lands in a
  // voxel at a random place in a table far larger than the cache, so the second pass prefetches
  // the table slot and then the voxel of the points a little ahead. The sums are added in pixel
  // order, as a single pass would.
  struct Contribution {
    std::uint64_t key;
    float w, ox, oy, oz, nx, ny, nz;
    std::uint8_t r, g, b;
  };
  thread_local std::vector<Contribution> points;
  points.clear();
  for (int y = 0; y < depth.height; y += stride)
    for (int x = 0; x < depth.width; x += stride) {
      const std::size_t i = depth.index(x, y);
      if (!depth.usable[i]) continue;
      const glm::dvec3 pc(depth.points[i]);
      if (pc.z > m_options.maxDepth) continue;
      const glm::dvec3 pw = r * pc + t;
      const glm::dvec3 nw = r * glm::dvec3(depth.normals[i]);
      const double fx = std::floor(pw.x * inv), fy = std::floor(pw.y * inv), fz = std::floor(pw.z * inv);
      const double z2 = std::max(0.25, pc.z * pc.z);
      Contribution c;
      c.key = pack(static_cast<std::int64_t>(fx), static_cast<std::int64_t>(fy), static_cast<std::int64_t>(fz));
      c.w = static_cast<float>(1.0 / (z2 * z2));
      c.ox = static_cast<float>(pw.x * inv - fx);
      c.oy = static_cast<float>(pw.y * inv - fy);
      c.oz = static_cast<float>(pw.z * inv - fz);
      c.nx = static_cast<float>(nw.x);
      c.ny = static_cast<float>(nw.y);
      c.nz = static_cast<float>(nw.z);
      c.r = colour ? rgb.at(x, y, 0) : 0;
      c.g = colour ? rgb.at(x, y, 1) : 0;
      c.b = colour ? rgb.at(x, y, 2) : 0;
      points.push_back(c);
    }
  constexpr std::size_t kSlotAhead = 16, kVoxelAhead = 8;
  for (std::size_t j = 0; j < points.size(); ++j) {
    if (j + kSlotAhead < points.size() && !m_slots.empty())
      __builtin_prefetch(&m_slots[slotOf(points[j + kSlotAhead].key, m_slots.size() - 1)]);
    if (j + kVoxelAhead < points.size())
      if (auto ahead = find(points[j + kVoxelAhead].key)) __builtin_prefetch(&m_voxels[*ahead]);
    const Contribution& c = points[j];
    Voxel& v = m_voxels[findOrAdd(c.key)];
    const float w = c.w;
    v.sumW += w;
    v.px += w * c.ox;
    v.py += w * c.oy;
    v.pz += w * c.oz;
    if (colour) {
      v.r += w * c.r;
      v.g += w * c.g;
      v.b += w * c.b;
    }
    v.nx += w * c.nx;
    v.ny += w * c.ny;
    v.nz += w * c.nz;
    ++v.count;
  }
}

core::PointCloud VoxelMap::extract() const {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys;
  keys.reserve(m_voxels.size());
  for (std::size_t i = 0; i < m_voxels.size(); ++i) {
    const Voxel& v = m_voxels[i];
    if (v.count >= static_cast<std::uint32_t>(std::max(1, m_options.minObservations)) && v.sumW > 0)
      keys.emplace_back(m_keys[i], static_cast<std::uint32_t>(i));
  }
  std::sort(keys.begin(), keys.end());
  core::PointCloud cloud;
  cloud.reserve(keys.size(), true, true);
  for (const auto& [k, index] : keys) {
    const Voxel& v = m_voxels[index];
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
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keys;
    keys.reserve(n);
    for (std::size_t i = 0; i < m_keys.size(); ++i) keys.emplace_back(m_keys[i], static_cast<std::uint32_t>(i));
    std::sort(keys.begin(), keys.end());
    for (const auto& [k, index] : keys) {
      out.write(reinterpret_cast<const char*>(&k), sizeof(k));
      out.write(reinterpret_cast<const char*>(&m_voxels[index]), sizeof(Voxel));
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
  std::vector<Voxel> voxels;
  std::vector<std::uint64_t> keys;
  voxels.reserve(n);
  keys.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    std::uint64_t k;
    Voxel v;
    in.read(reinterpret_cast<char*>(&k), sizeof(k));
    in.read(reinterpret_cast<char*>(&v), sizeof(Voxel));
    if (!in) return core::fail("mapping::VoxelMap::load(): {}: truncated at voxel {} of {}", path.string(), i, n);
    if (k == kEmpty || (!keys.empty() && k <= keys.back()))
      return core::fail("mapping::VoxelMap::load(): {}: voxel {} of {}: keys not strictly increasing", path.string(),
                        i, n);
    voxels.push_back(v);
    keys.push_back(k);
  }
  m_voxels = std::move(voxels);
  m_keys = std::move(keys);
  std::size_t slots = 1u << 16;
  while (2 * (m_voxels.size() + 1) > slots) slots *= 2;
  rehash(slots);
  return {};
}

}  // namespace bsvr::mapping
