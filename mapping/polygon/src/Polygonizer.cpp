#include "bsvr/mapping/polygon/Polygonizer.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <numbers>
#include <thread>
#include <vector>

#include "PlanePolygons.h"

namespace bsvr::mapping {

const char* toString(PlaneClass planeClass) {
  switch (planeClass) {
    case PlaneClass::Floor: return "floor";
    case PlaneClass::Ceiling: return "ceiling";
    case PlaneClass::Wall: return "wall";
    case PlaneClass::Other: return "other";
  }
  return "other";
}

double Polygon2::area() const {
  double a = std::abs(detail::signedArea(outer));
  for (const auto& h : holes) a -= std::abs(detail::signedArea(h));
  return a;
}

std::size_t PolygonMap::triangleCount() const {
  std::size_t n = 0;
  for (const auto& p : planes) n += p.mesh.triangleCount();
  return n;
}

std::size_t PolygonMap::polygonCount() const {
  std::size_t n = 0;
  for (const auto& p : planes) n += p.polygons.size();
  return n;
}

namespace {

using detail::Moments;
using detail::PlaneFit;
using Clock = std::chrono::steady_clock;

constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
constexpr int kAxisBits = 21;
constexpr std::int64_t kAxisMax = (std::int64_t{1} << kAxisBits) - 1;

// Open-addressing hash from a cell's packed integer coordinates to its dense index: the downsample
// touches every point once, so this must be cheaper than std::unordered_map's node allocations.
class CellTable {
 public:
  explicit CellTable(std::size_t expected) { rehash(std::max<std::size_t>(1024, expected * 2)); }

  std::uint32_t findOrInsert(std::uint64_t key, std::vector<std::uint64_t>& keysById) {
    std::size_t slot = hash(key) & m_mask;
    while (true) {
      if (m_keys[slot] == key) return m_ids[slot];
      if (m_keys[slot] == kEmpty) break;
      slot = (slot + 1) & m_mask;
    }
    const auto id = static_cast<std::uint32_t>(keysById.size());
    keysById.push_back(key);
    m_keys[slot] = key;
    m_ids[slot] = id;
    if (++m_size * 2 > m_keys.size()) rehash(m_keys.size() * 2);
    return id;
  }

  std::int64_t find(std::uint64_t key) const {
    std::size_t slot = hash(key) & m_mask;
    while (true) {
      if (m_keys[slot] == key) return m_ids[slot];
      if (m_keys[slot] == kEmpty) return -1;
      slot = (slot + 1) & m_mask;
    }
  }

 private:
  static std::uint64_t hash(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return k;
  }
  void rehash(std::size_t capacity) {
    std::size_t cap = 1;
    while (cap < capacity) cap <<= 1;
    std::vector<std::uint64_t> oldKeys = std::move(m_keys);
    std::vector<std::uint32_t> oldIds = std::move(m_ids);
    m_keys.assign(cap, kEmpty);
    m_ids.assign(cap, 0);
    m_mask = cap - 1;
    for (std::size_t i = 0; i < oldKeys.size(); ++i) {
      if (oldKeys[i] == kEmpty) continue;
      std::size_t slot = hash(oldKeys[i]) & m_mask;
      while (m_keys[slot] != kEmpty) slot = (slot + 1) & m_mask;
      m_keys[slot] = oldKeys[i];
      m_ids[slot] = oldIds[i];
    }
  }

  std::vector<std::uint64_t> m_keys;
  std::vector<std::uint32_t> m_ids;
  std::size_t m_mask = 0;
  std::size_t m_size = 0;
};

std::uint64_t packKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  return static_cast<std::uint64_t>(x) | (static_cast<std::uint64_t>(y) << kAxisBits) |
         (static_cast<std::uint64_t>(z) << (2 * kAxisBits));
}
std::array<std::int64_t, 3> unpackKey(std::uint64_t k) {
  return {static_cast<std::int64_t>(k & kAxisMax), static_cast<std::int64_t>((k >> kAxisBits) & kAxisMax),
          static_cast<std::int64_t>((k >> (2 * kAxisBits)) & kAxisMax)};
}

// Runs f(begin, end, thread) over [0, n) in one contiguous chunk per thread.
template <class F>
void parallelChunks(std::size_t n, int threads, F&& f) {
  const std::size_t t = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(threads), n / 4096 + 1));
  if (t == 1) {
    f(std::size_t{0}, n, 0);
    return;
  }
  std::vector<std::thread> pool;
  for (std::size_t k = 0; k < t; ++k)
    pool.emplace_back([&, k]() { f(n * k / t, n * (k + 1) / t, static_cast<int>(k)); });
  for (auto& th : pool) th.join();
}

// Runs f(i) for i in [0, n) with dynamic scheduling (planes differ widely in size).
template <class F>
void parallelItems(std::size_t n, int threads, F&& f) {
  std::atomic<std::size_t> next{0};
  auto work = [&]() {
    for (std::size_t i = next++; i < n; i = next++) f(i);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads && static_cast<std::size_t>(k) < n; ++k) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
}

struct Region {
  Moments moments;
  glm::dvec3 normalSum{0.0};
  std::size_t cells = 0;
};

struct Plane {
  glm::dvec3 normal{0.0, 0.0, 1.0};  // oriented, relative frame
  glm::dvec3 mean{0.0};              // relative frame
  Moments moments;
  glm::dvec3 normalSum{0.0};
  double offset() const { return -glm::dot(normal, mean); }
};

// Faces the observed side: along the points' summed normals when the cloud has them, else towards
// the cloud's centre (the origin of the relative frame), which indoors is where the sensor was.
glm::dvec3 orient(glm::dvec3 n, const glm::dvec3& normalSum, const glm::dvec3& mean, bool haveNormals) {
  const double s = haveNormals ? glm::dot(n, normalSum) : -glm::dot(n, mean);
  return s < 0.0 ? -n : n;
}

PlaneClass classify(const glm::dvec3& n, double height, const PolygonOptions& o) {
  const double tilt = o.classTiltDeg * std::numbers::pi / 180.0;
  if (std::abs(n.z) >= std::cos(tilt)) {
    if (height <= o.floorMaxZ) return PlaneClass::Floor;
    if (height >= o.ceilingMinZ) return PlaneClass::Ceiling;
    return PlaneClass::Other;
  }
  if (std::abs(n.z) <= std::sin(tilt)) return PlaneClass::Wall;
  return PlaneClass::Other;
}

core::Error cancelledError() { return core::fail("mapping::polygonize(): cancelled"); }

}  // namespace

core::Result<PolygonMap> polygonize(const core::PointCloud& cloud, const PolygonOptions& options,
                                    core::Progress& progress) {
  constexpr const char* fn = "mapping::polygonize()";
  if (cloud.empty()) return core::fail("{}: the cloud is empty", fn);
  if (auto st = cloud.validate(); !st) return core::fail("{}: {}", fn, st.message());
  if (!(options.voxelSize > 0.0) || !(options.cellSize > 0.0) || !(options.texelSize > 0.0) ||
      !(options.inlierDistance > 0.0) || options.maxTextureSize < 1)
    return core::fail("{}: voxelSize, cellSize, texelSize, inlierDistance and maxTextureSize must be positive", fn);
  try {
    const auto t0 = Clock::now();
    auto lap = Clock::now();
    PolygonMap map;
    map.options = options;
    map.inputPoints = cloud.size();
    auto stage = [&](const char* name) {
      const auto now = Clock::now();
      map.timings.push_back({name, std::chrono::duration<double>(now - lap).count()});
      lap = now;
    };
    const int threads = options.threads > 0 ? options.threads
                                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const bool haveNormals = cloud.hasNormals();
    map.normalsComputed = !haveNormals;
    progress.begin("polygonize", 6);

    // 1. Downsample: cell of every point, moments and summed normals per cell.
    glm::vec3 lo, hi;
    cloud.bounds(lo, hi);
    const glm::dvec3 ref = (glm::dvec3(lo) + glm::dvec3(hi)) * 0.5;
    const double vox = options.voxelSize;
    const glm::dvec3 extent = (glm::dvec3(hi) - glm::dvec3(lo)) / vox;
    if (extent.x >= kAxisMax - 2 || extent.y >= kAxisMax - 2 || extent.z >= kAxisMax - 2)
      return core::fail("{}: the cloud spans {:.0f} x {:.0f} x {:.0f} m, too large for {} m voxels", fn,
                        hi.x - lo.x, hi.y - lo.y, hi.z - lo.z, vox);
    const std::size_t N = cloud.size();
    std::vector<std::uint32_t> cellOf(N);
    std::vector<std::uint64_t> cellKeys;
    std::vector<Moments> cellMoments;
    std::vector<glm::vec3> cellNormalSum;
    {
      CellTable table(N / 16);
      cellKeys.reserve(N / 16);
      for (std::size_t i = 0; i < N; ++i) {
        const glm::vec3& p = cloud.positions[i];
        const auto x = static_cast<std::int64_t>((p.x - lo.x) / vox) + 1;
        const auto y = static_cast<std::int64_t>((p.y - lo.y) / vox) + 1;
        const auto z = static_cast<std::int64_t>((p.z - lo.z) / vox) + 1;
        const std::uint32_t id = table.findOrInsert(packKey(x, y, z), cellKeys);
        cellOf[i] = id;
        if (id == cellMoments.size()) {
          cellMoments.emplace_back();
          cellNormalSum.emplace_back(0.0f);
        }
        cellMoments[id].add(glm::dvec3(p) - ref);
        if (haveNormals) cellNormalSum[id] += cloud.normals[i];
        if ((i & 0xFFFFF) == 0 && progress.cancelled()) return cancelledError();
      }
      const std::size_t C = cellKeys.size();
      map.cells = C;
      stage("downsample");

      // Neighbourhoods (26-connected) over the hash grid, once for all later stages.
      std::vector<std::uint32_t> neighbours(C * 26);
      std::vector<std::uint8_t> neighbourCount(C, 0);
      parallelChunks(C, threads, [&](std::size_t b, std::size_t e, int) {
        for (std::size_t c = b; c < e; ++c) {
          const auto k = unpackKey(cellKeys[c]);
          std::uint8_t m = 0;
          for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
              for (int dx = -1; dx <= 1; ++dx) {
                if (!dx && !dy && !dz) continue;
                const std::int64_t id = table.find(packKey(k[0] + dx, k[1] + dy, k[2] + dz));
                if (id >= 0) neighbours[c * 26 + m++] = static_cast<std::uint32_t>(id);
              }
          neighbourCount[c] = m;
        }
      });
      if (progress.cancelled()) return cancelledError();

      // Cell normals and flatness (seed order): averaged point normals, or PCA over the neighbourhood.
      std::vector<glm::dvec3> cellNormal(C);
      std::vector<float> flatness(C);
      parallelChunks(C, threads, [&](std::size_t b, std::size_t e, int) {
        for (std::size_t c = b; c < e; ++c) {
          if (haveNormals) {
            const glm::dvec3 s(cellNormalSum[c]);
            const double len = glm::length(s);
            cellNormal[c] = len > 1e-12 ? s / len : glm::dvec3(0.0, 0.0, 1.0);
            flatness[c] = static_cast<float>(len / cellMoments[c].n);
          } else {
            Moments m = cellMoments[c];
            for (std::uint8_t j = 0; j < neighbourCount[c]; ++j) m.add(cellMoments[neighbours[c * 26 + j]]);
            const PlaneFit fit = detail::fitPlane(m);
            cellNormal[c] = fit.normal;
            const glm::dvec3 mu = m.mean();
            const double trace = m.xx / m.n + m.yy / m.n + m.zz / m.n - glm::dot(mu, mu);
            flatness[c] = m.n >= 5 && trace > 0.0 ? static_cast<float>(1.0 - 3.0 * fit.meanSquare / trace) : 0.0f;
          }
        }
      });
      stage("normals");
      progress.set(1);
      if (progress.cancelled()) return cancelledError();

      // 2. Region growing, flattest seeds first.
      std::vector<std::uint32_t> order;
      order.reserve(C);
      for (std::uint32_t c = 0; c < C; ++c)
        if (cellMoments[c].n >= 2 && flatness[c] > 0.5f) order.push_back(c);
      std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return flatness[a] > flatness[b]; });
      const double cosGrow = std::cos(options.growAngleDeg * std::numbers::pi / 180.0);
      std::vector<std::int32_t> regionOf(C, -1);  // -2: a seed that grew too small a region
      std::vector<Region> regions;
      std::vector<std::uint32_t> members;
      for (std::uint32_t seed : order) {
        if (regionOf[seed] != -1) continue;
        const auto rid = static_cast<std::int32_t>(regions.size());
        members.assign(1, seed);
        regionOf[seed] = rid;
        Region region;
        region.moments = cellMoments[seed];
        region.normalSum = glm::dvec3(cellNormalSum[seed]);
        glm::dvec3 pn = cellNormal[seed];
        glm::dvec3 pc = cellMoments[seed].mean();
        std::size_t nextRefit = 8;
        for (std::size_t q = 0; q < members.size(); ++q) {
          const std::uint32_t c = members[q];
          for (std::uint8_t j = 0; j < neighbourCount[c]; ++j) {
            const std::uint32_t nb = neighbours[c * 26 + j];
            if (regionOf[nb] != -1) continue;
            if (std::abs(glm::dot(cellNormal[nb], pn)) < cosGrow) continue;
            if (std::abs(glm::dot(cellMoments[nb].mean() - pc, pn)) > options.growDistance) continue;
            regionOf[nb] = rid;
            members.push_back(nb);
            region.moments.add(cellMoments[nb]);
            region.normalSum += glm::dvec3(cellNormalSum[nb]);
            if (members.size() >= nextRefit) {
              nextRefit *= 2;
              const PlaneFit fit = detail::fitPlane(region.moments);
              if (fit.middle > 4.0 * fit.meanSquare) {  // a plane, not yet a strip
                pn = glm::dot(fit.normal, pn) < 0.0 ? -fit.normal : fit.normal;
                pc = fit.mean;
              }
            }
          }
        }
        if (members.size() < options.minRegionCells) {
          for (std::uint32_t c : members) regionOf[c] = -1;
          regionOf[seed] = -2;
          continue;
        }
        region.cells = members.size();
        regions.push_back(region);
      }
      map.regions = regions.size();
      stage("regions");
      progress.set(2);
      if (progress.cancelled()) return cancelledError();

      // 3. Planes per region, coplanar regions merged (largest first).
      std::vector<std::size_t> regionOrder(regions.size());
      for (std::size_t r = 0; r < regions.size(); ++r) regionOrder[r] = r;
      std::sort(regionOrder.begin(), regionOrder.end(),
                [&](std::size_t a, std::size_t b) { return regions[a].moments.n > regions[b].moments.n; });
      const double cosMerge = std::cos(options.mergeAngleDeg * std::numbers::pi / 180.0);
      std::vector<Plane> planes;
      std::vector<std::int32_t> planeOfRegion(regions.size(), -1);
      for (std::size_t r : regionOrder) {
        const PlaneFit fit = detail::fitPlane(regions[r].moments);
        const glm::dvec3 n = orient(fit.normal, regions[r].normalSum, fit.mean, haveNormals);
        std::int32_t target = -1;
        for (std::size_t p = 0; p < planes.size() && target < 0; ++p) {
          const Plane& pl = planes[p];
          if (glm::dot(n, pl.normal) < cosMerge) continue;
          if (std::abs(glm::dot(fit.mean - pl.mean, pl.normal)) > options.mergeDistance) continue;
          if (std::abs(glm::dot(pl.mean - fit.mean, n)) > options.mergeDistance) continue;
          target = static_cast<std::int32_t>(p);
        }
        if (target < 0) {
          Plane pl;
          pl.normal = n;
          pl.mean = fit.mean;
          pl.moments = regions[r].moments;
          pl.normalSum = regions[r].normalSum;
          target = static_cast<std::int32_t>(planes.size());
          planes.push_back(pl);
        } else {
          Plane& pl = planes[static_cast<std::size_t>(target)];
          pl.moments.add(regions[r].moments);
          pl.normalSum += regions[r].normalSum;
          const PlaneFit merged = detail::fitPlane(pl.moments);
          pl.normal = glm::dot(merged.normal, pl.normal) < 0.0 ? -merged.normal : merged.normal;
          pl.mean = merged.mean;
        }
        planeOfRegion[r] = target;
      }
      map.mergedPlanes = planes.size();
      stage("merge");
      progress.set(3);
      if (progress.cancelled()) return cancelledError();
      if (planes.empty()) return core::fail("{}: no planar region of at least {} cells of {} m in {} points", fn,
                                            options.minRegionCells, vox, N);

      // 4. Every point to the nearest passing plane among its own and its neighbours' cells.
      constexpr int kCandidates = 4;
      std::vector<std::int32_t> candidates(C * kCandidates, -1);
      parallelChunks(C, threads, [&](std::size_t b, std::size_t e, int) {
        for (std::size_t c = b; c < e; ++c) {
          std::int32_t* cand = &candidates[c * kCandidates];
          int m = 0;
          auto push = [&](std::int32_t region) {
            if (region < 0 || m == kCandidates) return;
            const std::int32_t p = planeOfRegion[static_cast<std::size_t>(region)];
            for (int j = 0; j < m; ++j)
              if (cand[j] == p) return;
            cand[m++] = p;
          };
          push(regionOf[c]);
          for (std::uint8_t j = 0; j < neighbourCount[c]; ++j) push(regionOf[neighbours[c * 26 + j]]);
        }
      });
      std::vector<glm::dvec4> eq(planes.size());
      for (std::size_t p = 0; p < planes.size(); ++p) eq[p] = glm::dvec4(planes[p].normal, planes[p].offset());
      const double cosInlier = std::cos(options.inlierAngleDeg * std::numbers::pi / 180.0);
      std::vector<std::int32_t> label(N, -1);
      std::vector<std::vector<Moments>> threadMoments(static_cast<std::size_t>(threads), std::vector<Moments>(planes.size()));
      std::atomic<bool> cancelled{false};
      parallelChunks(N, threads, [&](std::size_t b, std::size_t e, int t) {
        auto& mom = threadMoments[static_cast<std::size_t>(t)];
        for (std::size_t i = b; i < e; ++i) {
          if ((i & 0xFFFFF) == 0 && progress.cancelled()) {
            cancelled = true;
            return;
          }
          const std::int32_t* cand = &candidates[static_cast<std::size_t>(cellOf[i]) * kCandidates];
          const glm::dvec3 x = glm::dvec3(cloud.positions[i]) - ref;
          double best = options.inlierDistance;
          std::int32_t bestPlane = -1;
          for (int j = 0; j < kCandidates && cand[j] >= 0; ++j) {
            const glm::dvec4& q = eq[static_cast<std::size_t>(cand[j])];
            const double d = std::abs(q.x * x.x + q.y * x.y + q.z * x.z + q.w);
            if (d > best) continue;
            if (haveNormals) {
              const glm::vec3& pn = cloud.normals[i];
              if (std::abs(q.x * pn.x + q.y * pn.y + q.z * pn.z) < cosInlier) continue;
            }
            best = d;
            bestPlane = cand[j];
          }
          label[i] = bestPlane;
          if (bestPlane >= 0) mom[static_cast<std::size_t>(bestPlane)].add(x);
        }
      });
      if (cancelled || progress.cancelled()) return cancelledError();
      std::vector<Moments> inlierMoments(planes.size());
      for (const auto& tm : threadMoments)
        for (std::size_t p = 0; p < planes.size(); ++p) inlierMoments[p].add(tm[p]);

      // Final least-squares planes over the inliers; planes with too few points dropped.
      std::vector<std::int32_t> keptIndex(planes.size(), -1);
      std::vector<PolygonPlane> out;
      for (std::size_t p = 0; p < planes.size(); ++p) {
        const auto count = static_cast<std::size_t>(inlierMoments[p].n);
        if (count < std::max<std::size_t>(options.minPlanePoints, 3)) {
          ++map.droppedPlanes;
          map.droppedPlanePoints += count;
          continue;
        }
        const PlaneFit fit = detail::fitPlane(inlierMoments[p]);
        const glm::dvec3 n = glm::dot(fit.normal, planes[p].normal) < 0.0 ? -fit.normal : fit.normal;
        PolygonPlane pl;
        pl.origin = ref + fit.mean;
        pl.plane = glm::dvec4(n, -glm::dot(n, pl.origin));
        pl.inliers = count;
        pl.rms = std::sqrt(fit.meanSquare);
        pl.planeClass = classify(n, pl.origin.z, options);
        if (std::abs(n.z) < 0.9) {
          pl.v = glm::normalize(glm::dvec3(0, 0, 1) - n.z * n);
          pl.u = glm::cross(pl.v, n);
        } else {
          pl.u = glm::normalize(glm::dvec3(1, 0, 0) - n.x * n);
          pl.v = glm::cross(n, pl.u);
        }
        keptIndex[p] = static_cast<std::int32_t>(out.size());
        out.push_back(std::move(pl));
      }
      for (std::size_t i = 0; i < N; ++i)
        if (label[i] >= 0) label[i] = keptIndex[static_cast<std::size_t>(label[i])];
      stage("assign");
      progress.set(4);
      if (progress.cancelled()) return cancelledError();

      // 5. Polygons, triangles and textures per plane (largest first, planes in parallel).
      std::vector<std::size_t> offsets(out.size() + 1, 0);
      for (std::size_t i = 0; i < N; ++i)
        if (label[i] >= 0) ++offsets[static_cast<std::size_t>(label[i]) + 1];
      for (std::size_t p = 0; p < out.size(); ++p) offsets[p + 1] += offsets[p];
      std::vector<std::uint32_t> byPlane(offsets.back());
      {
        std::vector<std::size_t> fill(offsets.begin(), offsets.end() - 1);
        for (std::size_t i = 0; i < N; ++i)
          if (label[i] >= 0) byPlane[fill[static_cast<std::size_t>(label[i])]++] = static_cast<std::uint32_t>(i);
      }
      std::vector<std::size_t> planeOrder(out.size());
      for (std::size_t p = 0; p < out.size(); ++p) planeOrder[p] = p;
      std::sort(planeOrder.begin(), planeOrder.end(), [&](std::size_t a, std::size_t b) { return out[a].inliers > out[b].inliers; });
      std::vector<char> built(out.size(), 0);
      parallelItems(out.size(), threads, [&](std::size_t k) {
        if (progress.cancelled()) return;
        const std::size_t p = planeOrder[k];
        std::vector<std::uint32_t> idx(byPlane.begin() + static_cast<std::ptrdiff_t>(offsets[p]),
                                       byPlane.begin() + static_cast<std::ptrdiff_t>(offsets[p + 1]));
        built[p] = detail::buildPlanePolygons(cloud, idx, options, out[p]) ? 1 : 0;
      });
      if (progress.cancelled()) return cancelledError();
      stage("polygons");
      progress.set(5);

      // Keep the planes with polygons, ordered by class and size, named per class.
      std::vector<std::size_t> keep;
      for (std::size_t p = 0; p < out.size(); ++p) {
        if (built[p]) {
          keep.push_back(p);
        } else {
          ++map.droppedPlanes;
          map.droppedPlanePoints += out[p].inliers;
          for (std::size_t j = offsets[p]; j < offsets[p + 1]; ++j) label[byPlane[j]] = -1;
        }
      }
      std::sort(keep.begin(), keep.end(), [&](std::size_t a, std::size_t b) {
        if (out[a].planeClass != out[b].planeClass) return out[a].planeClass < out[b].planeClass;
        return out[a].inliers > out[b].inliers;
      });
      std::array<int, 4> perClass{};
      for (std::size_t p : keep) {
        PolygonPlane& pl = out[p];
        const int idx = perClass[static_cast<std::size_t>(pl.planeClass)]++;
        char buf[16];
        std::snprintf(buf, sizeof buf, "_%03d", idx);
        pl.name = std::string(toString(pl.planeClass)) + buf;
        pl.mesh.name = pl.name;
        for (std::size_t m = 0; m < pl.mesh.materials.size(); ++m) {
          pl.mesh.materials[m].name = pl.name + "_" + std::to_string(m);
          if (pl.mesh.materials[m].baseColorTexture >= 0)
            pl.mesh.textures[static_cast<std::size_t>(pl.mesh.materials[m].baseColorTexture)].name = pl.mesh.materials[m].name;
        }
        map.planes.push_back(std::move(pl));
      }

      // Residual: the points on no kept plane, with their attributes, averaged per residual voxel.
      std::size_t residual = 0;
      for (std::size_t i = 0; i < N; ++i) residual += label[i] < 0;
      map.residualInputPoints = residual;
      const bool colours = cloud.hasColors();
      if (options.residualVoxelSize > 0.0) {
        const double rv = options.residualVoxelSize;
        const glm::dvec3 rext = (glm::dvec3(hi) - glm::dvec3(lo)) / rv;
        if (rext.x >= kAxisMax - 2 || rext.y >= kAxisMax - 2 || rext.z >= kAxisMax - 2)
          return core::fail("{}: the cloud is too large for {} m residual voxels", fn, rv);
        CellTable rtable(residual / 4 + 16);
        std::vector<std::uint64_t> rkeys;
        std::vector<glm::dvec3> psum, csum, nsum;
        std::vector<std::uint32_t> rcount;
        for (std::size_t i = 0; i < N; ++i) {
          if (label[i] >= 0) continue;
          const glm::vec3& p = cloud.positions[i];
          const std::uint32_t id = rtable.findOrInsert(
              packKey(static_cast<std::int64_t>((p.x - lo.x) / rv) + 1, static_cast<std::int64_t>((p.y - lo.y) / rv) + 1,
                      static_cast<std::int64_t>((p.z - lo.z) / rv) + 1),
              rkeys);
          if (id == rcount.size()) {
            psum.emplace_back(0.0);
            csum.emplace_back(0.0);
            nsum.emplace_back(0.0);
            rcount.push_back(0);
          }
          psum[id] += glm::dvec3(p);
          if (colours) csum[id] += glm::dvec3(cloud.colors[i]);
          if (haveNormals) nsum[id] += glm::dvec3(cloud.normals[i]);
          ++rcount[id];
        }
        map.residual.reserve(rcount.size(), colours, haveNormals);
        for (std::size_t c = 0; c < rcount.size(); ++c) {
          const double k = rcount[c];
          map.residual.positions.emplace_back(psum[c] / k);
          if (colours) map.residual.colors.emplace_back(glm::u8vec3(glm::clamp(glm::round(csum[c] / k), 0.0, 255.0)));
          if (haveNormals) {
            const double len = glm::length(nsum[c]);
            map.residual.normals.emplace_back(len > 1e-9 ? nsum[c] / len : glm::dvec3(0.0, 0.0, 1.0));
          }
        }
      } else {
        map.residual.reserve(residual, colours, haveNormals);
        for (std::size_t i = 0; i < N; ++i) {
          if (label[i] >= 0) continue;
          map.residual.positions.push_back(cloud.positions[i]);
          if (colours) map.residual.colors.push_back(cloud.colors[i]);
          if (haveNormals) map.residual.normals.push_back(cloud.normals[i]);
        }
      }
      stage("residual");
    }
    if (map.planes.empty()) return core::fail("{}: no plane kept ({} found, all with fewer than {} points or no piece of {} m^2)",
                                              fn, map.mergedPlanes, options.minPlanePoints, options.minPieceArea);
    map.timings.push_back({"total", std::chrono::duration<double>(Clock::now() - t0).count()});
    progress.set(6);
    progress.end();
    return map;
  } catch (const std::exception& e) {
    return core::fail("{}: {}", fn, e.what());
  }
}

}  // namespace bsvr::mapping
