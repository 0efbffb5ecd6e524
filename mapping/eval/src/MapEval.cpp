#include "bsvr/mapping/eval/MapEval.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <nanoflann.hpp>
#include <nlohmann/json.hpp>
#include <vtkCellArray.h>
#include <vtkGenericCell.h>
#include <vtkNew.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStaticCellLocator.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <memory>
#include <numbers>
#include <random>

#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Ply.h"

namespace bsvr::mapping {
namespace {

bool finite(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

core::Status checkMesh(const core::Mesh& truth, const char* fn) {
  if (truth.triangleCount() == 0) return core::fail("{}: the truth mesh has no triangles", fn);
  for (std::size_t i = 0; i < truth.positions.size(); ++i)
    if (!finite(glm::dvec3(truth.positions[i])))
      return core::fail("{}: truth mesh vertex {} is not finite", fn, i);
  for (std::size_t i = 0; i < truth.indices.size(); ++i)
    if (truth.indices[i] >= truth.positions.size())
      return core::fail("{}: truth mesh index {} ({}) is out of range ({} vertices)", fn, i, truth.indices[i],
                        truth.positions.size());
  return {};
}

core::Status checkPoints(const std::vector<glm::vec3>& points, const char* fn) {
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!finite(glm::dvec3(points[i]))) return core::fail("{}: cloud point {} is not finite", fn, i);
  return {};
}

// nanoflann's dataset adaptor over the cloud's positions.
struct CloudAdaptor {
  const std::vector<glm::vec3>* pts;
  std::size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using CloudTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3, std::uint32_t>;

// Sutherland-Hodgman against z >= lo and z <= hi: the part of a triangle in the wall band, as a
// convex polygon (empty when it lies outside).
std::vector<glm::dvec3> clipToBand(const std::array<glm::dvec3, 3>& tri, double lo, double hi) {
  std::vector<glm::dvec3> poly(tri.begin(), tri.end());
  auto clip = [&poly](double level, bool keepAbove) {
    std::vector<glm::dvec3> out;
    const std::size_t n = poly.size();
    for (std::size_t i = 0; i < n; ++i) {
      const glm::dvec3& a = poly[i];
      const glm::dvec3& b = poly[(i + 1) % n];
      const double da = keepAbove ? a.z - level : level - a.z;
      const double db = keepAbove ? b.z - level : level - b.z;
      if (da >= 0) out.push_back(a);
      if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
    }
    poly = std::move(out);
  };
  clip(lo, true);
  if (!poly.empty()) clip(hi, false);
  return poly;
}

bool freeAt(const core::OccupancyGrid& grid, const glm::dvec3& p) {
  int x, y;
  return grid.worldToCell({p.x, p.y}, x, y) && grid.state(x, y) == core::CellState::Free;
}

// A face at p looks into free space along d when the cell `probe` metres away is Free and no
// Occupied cell lies on the way, the face's own cell excepted (a wall face inside a cell belongs to
// it). Without the walk, the outer face of a wall exactly `probe` thick would probe to the inner
// face's cell boundary and count as seen from the room whenever rounding puts it on the free side.
bool facesFreeSpace(const core::OccupancyGrid& grid, const glm::dvec3& p, const glm::dvec3& d, double probe) {
  if (!freeAt(grid, p + d * probe)) return false;
  int ox = 0, oy = 0;
  const glm::dvec3 behind = p - d * 1e-4;
  const bool own = grid.worldToCell({behind.x, behind.y}, ox, oy);
  const double step = 0.25 * grid.resolution();
  for (double t = step; t < probe; t += step) {
    const glm::dvec3 q = p + d * t;
    int x, y;
    if (!grid.worldToCell({q.x, q.y}, x, y)) return false;
    if (own && x == ox && y == oy) continue;
    if (grid.state(x, y) == core::CellState::Occupied) return false;
  }
  return true;
}

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - static_cast<double>(lo));
}

}  // namespace

DistanceStats computeDistanceStats(const std::vector<double>& distances, double maxDistance) {
  DistanceStats s;
  s.count = distances.size();
  if (distances.empty()) return s;
  std::vector<double> in;
  in.reserve(distances.size());
  double sumSqAll = 0;
  std::size_t w1 = 0, w2 = 0, w5 = 0;
  for (double d : distances) {
    sumSqAll += d * d;
    s.maxAll = std::max(s.maxAll, d);
    w1 += d <= 0.01;
    w2 += d <= 0.02;
    w5 += d <= 0.05;
    if (d <= maxDistance) in.push_back(d);
  }
  const double n = static_cast<double>(s.count);
  s.rmsAll = std::sqrt(sumSqAll / n);
  s.within1cm = w1 / n;
  s.within2cm = w2 / n;
  s.within5cm = w5 / n;
  s.inliers = in.size();
  s.outliers = s.count - s.inliers;
  s.outlierShare = static_cast<double>(s.outliers) / n;
  if (in.empty()) return s;
  std::sort(in.begin(), in.end());
  double sum = 0, sumSq = 0;
  for (double d : in) {
    sum += d;
    sumSq += d * d;
  }
  const double m = static_cast<double>(in.size());
  s.rms = std::sqrt(sumSq / m);
  s.mean = sum / m;
  s.median = percentile(in, 0.5);
  s.p95 = percentile(in, 0.95);
  s.max = in.back();
  return s;
}

core::Result<std::vector<double>> pointToMeshDistances(const std::vector<glm::vec3>& points, const core::Mesh& truth) {
  constexpr const char* fn = "mapping::pointToMeshDistances()";
  if (core::Status s = checkMesh(truth, fn); !s) return s.error();
  if (core::Status s = checkPoints(points, fn); !s) return s.error();
  try {
    vtkNew<vtkPoints> vp;
    vp->SetDataTypeToDouble();
    vp->SetNumberOfPoints(static_cast<vtkIdType>(truth.positions.size()));
    for (std::size_t i = 0; i < truth.positions.size(); ++i) {
      const glm::vec3& p = truth.positions[i];
      vp->SetPoint(static_cast<vtkIdType>(i), p.x, p.y, p.z);
    }
    vtkNew<vtkCellArray> tris;
    for (std::size_t t = 0; t < truth.triangleCount(); ++t) {
      const vtkIdType ids[3] = {truth.indices[3 * t], truth.indices[3 * t + 1], truth.indices[3 * t + 2]};
      tris->InsertNextCell(3, ids);
    }
    vtkNew<vtkPolyData> poly;
    poly->SetPoints(vp);
    poly->SetPolys(tris);
    vtkNew<vtkStaticCellLocator> locator;
    locator->SetDataSet(poly);
    locator->BuildLocator();

    // The bounded search visits only the bins near the point, which is most of the cloud; the
    // unbounded one is the fallback for points farther than that from every triangle.
    double b[6];
    poly->GetBounds(b);
    const double diag = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
                                  (b[5] - b[4]) * (b[5] - b[4]));
    const double radius = std::max(0.25, 0.01 * diag);
    vtkNew<vtkGenericCell> cell;
    std::vector<double> out(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      double x[3] = {points[i].x, points[i].y, points[i].z}, closest[3], d2 = 0;
      vtkIdType cellId = -1;
      int subId = 0, inside = 0;
      if (!locator->FindClosestPointWithinRadius(x, radius, closest, cell, cellId, subId, d2, inside))
        locator->FindClosestPoint(x, closest, cell, cellId, subId, d2);
      out[i] = std::sqrt(std::max(0.0, d2));
    }
    return out;
  } catch (const std::exception& e) {
    return core::fail("{}: VTK: {}", fn, e.what());
  }
}

core::Result<CoverageStats> evaluateCoverage(const core::Mesh& truth, const core::PointCloud& cloud, SurfaceKind kind,
                                             const core::OccupancyGrid* truthGrid, const MapEvalOptions& o) {
  constexpr const char* fn = "mapping::evaluateCoverage()";
  if (core::Status s = checkMesh(truth, fn); !s) return s.error();
  if (core::Status s = checkPoints(cloud.positions, fn); !s) return s.error();
  if (!(o.sampleSpacing > 0) || !(o.coverageRadius > 0))
    return core::fail("{}: sampleSpacing {} and coverageRadius {} must be > 0", fn, o.sampleSpacing, o.coverageRadius);

  constexpr double deg = std::numbers::pi / 180.0;
  const double wallMaxNz = std::sin(o.wallMaxTiltDeg * deg);
  const double floorMinNz = std::cos(o.floorMaxTiltDeg * deg);
  const double perArea = 1.0 / (o.sampleSpacing * o.sampleSpacing);

  // Samples (point + unit normal) on the selected faces.
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<glm::dvec3> samples, normals;
  CoverageStats s;
  for (std::size_t t = 0; t < truth.triangleCount(); ++t) {
    const std::array<glm::dvec3, 3> tri = {glm::dvec3(truth.positions[truth.indices[3 * t]]),
                                           glm::dvec3(truth.positions[truth.indices[3 * t + 1]]),
                                           glm::dvec3(truth.positions[truth.indices[3 * t + 2]])};
    const glm::dvec3 cr = glm::cross(tri[1] - tri[0], tri[2] - tri[0]);
    const double len = glm::length(cr);
    if (!(len > 0)) continue;  // degenerate
    const glm::dvec3 n = cr / len;
    std::vector<glm::dvec3> poly;
    if (kind == SurfaceKind::Wall) {
      if (std::abs(n.z) > wallMaxNz) continue;
      poly = clipToBand(tri, o.wallMinZ, o.wallMaxZ);
    } else {
      if (std::abs(n.z) < floorMinNz) continue;
      if (std::max({std::abs(tri[0].z), std::abs(tri[1].z), std::abs(tri[2].z)}) > o.floorMaxZ) continue;
      poly.assign(tri.begin(), tri.end());
    }
    // Fan over the (convex) clipped polygon; each piece gets area/spacing^2 samples, the fraction
    // rounded at random so that small triangles are not all dropped or all rounded up.
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      const glm::dvec3 a = poly[0], b = poly[k], c = poly[k + 1];
      const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
      s.area += area;
      const double expected = area * perArea;
      std::size_t count = static_cast<std::size_t>(expected);
      if (uni(rng) < expected - static_cast<double>(count)) ++count;
      for (std::size_t j = 0; j < count; ++j) {
        const double r1 = std::sqrt(uni(rng)), r2 = uni(rng);
        samples.push_back(a * (1 - r1) + b * (r1 * (1 - r2)) + c * (r1 * r2));
        normals.push_back(n);
      }
    }
  }

  std::unique_ptr<CloudTree> tree;
  CloudAdaptor adaptor{&cloud.positions};
  try {
    if (!cloud.empty()) {
      tree = std::make_unique<CloudTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(12));
      tree->buildIndex();
    }
  } catch (const std::exception& e) {
    return core::fail("{}: nanoflann: {}", fn, e.what());
  }
  const float r2 = static_cast<float>(o.coverageRadius * o.coverageRadius);
  const bool banded = kind == SurfaceKind::Wall && o.bandHeight > 0 && o.wallMaxZ > o.wallMinZ;
  if (banded) {
    const int n = static_cast<int>(std::ceil((o.wallMaxZ - o.wallMinZ) / o.bandHeight - 1e-9));
    for (int b = 0; b < n; ++b)
      s.bands.push_back({o.wallMinZ + b * o.bandHeight, std::min(o.wallMaxZ, o.wallMinZ + (b + 1) * o.bandHeight)});
  }
  auto bandOf = [&](double z) -> CoverageStats::Band* {
    if (s.bands.empty()) return nullptr;
    const int b = std::clamp(static_cast<int>((z - o.wallMinZ) / o.bandHeight), 0, static_cast<int>(s.bands.size()) - 1);
    return &s.bands[static_cast<std::size_t>(b)];
  };
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const glm::dvec3& p = samples[i];
    if (truthGrid && !facesFreeSpace(*truthGrid, p, normals[i], o.freeProbe) &&
        !facesFreeSpace(*truthGrid, p, -normals[i], o.freeProbe)) {
      ++s.hidden;
      continue;
    }
    ++s.samples;
    CoverageStats::Band* band = bandOf(p.z);
    if (band) ++band->samples;
    if (!tree) {
      if (o.keepUncovered) s.uncovered.emplace_back(p);
      continue;
    }
    const float q[3] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
    std::uint32_t idx = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> rs(1);
    rs.init(&idx, &d2);
    tree->findNeighbors(rs, q, nanoflann::SearchParams(10));
    if (rs.size() > 0 && d2 <= r2) {
      ++s.covered;
      if (band) ++band->covered;
    } else if (o.keepUncovered) {
      s.uncovered.emplace_back(p);
    }
  }
  s.share = s.samples ? static_cast<double>(s.covered) / static_cast<double>(s.samples) : 0.0;
  for (CoverageStats::Band& b : s.bands)
    b.share = b.samples ? static_cast<double>(b.covered) / static_cast<double>(b.samples) : 0.0;
  return s;
}

LaserHeightStats laserHeightAgreement(const core::PointCloud& cloud, const core::OccupancyGrid& grid,
                                      const MapEvalOptions& o) {
  LaserHeightStats s;
  for (const glm::vec3& p : cloud.positions) {
    if (!(std::abs(p.z - o.laserHeight) < o.laserBand)) continue;
    ++s.band;
    int cx, cy;
    if (!grid.worldToCell({p.x, p.y}, cx, cy)) continue;
    bool hit = false;
    for (int dy = -1; dy <= 1 && !hit; ++dy)
      for (int dx = -1; dx <= 1 && !hit; ++dx)
        hit = grid.contains(cx + dx, cy + dy) && grid.state(cx + dx, cy + dy) == core::CellState::Occupied;
    s.onOccupied += hit;
  }
  s.share = s.band ? static_cast<double>(s.onOccupied) / static_cast<double>(s.band) : 0.0;
  return s;
}

core::Result<MapEvalResult> evaluateMap(const core::PointCloud& cloud, const core::Mesh& truth,
                                        const core::OccupancyGrid* mapGrid, const core::OccupancyGrid* truthGrid,
                                        const MapEvalOptions& options) {
  constexpr const char* fn = "mapping::evaluateMap()";
  if (cloud.empty()) return core::fail("{}: the cloud has no points", fn);
  if (!(options.maxDistance > 0)) return core::fail("{}: maxDistance {} must be > 0", fn, options.maxDistance);
  MapEvalResult r;
  r.options = options;
  r.cloudPoints = cloud.size();
  r.truthTriangles = truth.triangleCount();
  auto d = pointToMeshDistances(cloud.positions, truth);
  if (!d) return d.error();
  r.distance = computeDistanceStats(*d, options.maxDistance);
  auto walls = evaluateCoverage(truth, cloud, SurfaceKind::Wall, truthGrid, options);
  if (!walls) return walls.error();
  r.walls = *walls;
  auto floor = evaluateCoverage(truth, cloud, SurfaceKind::Floor, truthGrid, options);
  if (!floor) return floor.error();
  r.floor = *floor;
  if (mapGrid && !mapGrid->empty()) r.laserMapGrid = laserHeightAgreement(cloud, *mapGrid, options);
  if (truthGrid && !truthGrid->empty()) r.laserTruthGrid = laserHeightAgreement(cloud, *truthGrid, options);
  return r;
}

core::Result<MapEvalResult> evaluateMapFiles(const std::filesystem::path& mapDir, const std::filesystem::path& truthDir,
                                             const MapEvalOptions& options) {
  constexpr const char* fn = "mapping::evaluateMapFiles()";
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(mapDir, ec)) return core::fail("{}: {}: not a directory (expected a map bundle)", fn, mapDir.string());
  if (!fs::is_directory(truthDir, ec))
    return core::fail("{}: {}: not a directory (expected a `bsvr building generate` folder)", fn, truthDir.string());
  const fs::path cloudPath = mapDir / "cloud.ply";
  if (!fs::exists(cloudPath, ec))
    return core::fail("{}: {}: missing (not a map bundle written by `bsvr map`?)", fn, cloudPath.string());
  const fs::path meshPath = truthDir / "truth.glb";
  if (!fs::exists(meshPath, ec))
    return core::fail("{}: {}: missing (not a `bsvr building generate` folder?)", fn, meshPath.string());

  auto cloud = io::readPly(cloudPath);
  if (!cloud) return core::fail("{}: {}", fn, cloud.message());
  if (cloud->empty()) return core::fail("{}: {}: the cloud has no points", fn, cloudPath.string());
  auto model = io::readGltf(meshPath);
  if (!model) return core::fail("{}: {}", fn, model.message());
  const core::Mesh truth = model->flatten();
  if (truth.triangleCount() == 0) return core::fail("{}: {}: the model has no triangles", fn, meshPath.string());

  std::optional<core::OccupancyGrid> mapGrid, truthGrid;
  if (fs::exists(mapDir / "grid.yaml", ec)) {
    auto g = io::readMapYaml(mapDir / "grid.yaml");
    if (!g) return core::fail("{}: {}", fn, g.message());
    mapGrid = std::move(*g);
  }
  if (fs::exists(truthDir / "grid.yaml", ec)) {
    auto g = io::readMapYaml(truthDir / "grid.yaml");
    if (!g) return core::fail("{}: {}", fn, g.message());
    truthGrid = std::move(*g);
  }
  auto r = evaluateMap(*cloud, truth, mapGrid ? &*mapGrid : nullptr, truthGrid ? &*truthGrid : nullptr, options);
  if (!r) return core::fail("{}: {}: {}", fn, mapDir.string(), r.message());
  r->mapDir = mapDir;
  r->truthDir = truthDir;
  return r;
}

std::string toJson(const MapEvalResult& r, int indent) {
  using json = nlohmann::ordered_json;
  const auto& o = r.options;
  json j;
  j["map"] = r.mapDir.string();
  j["truth"] = r.truthDir.string();
  j["cloud_points"] = r.cloudPoints;
  j["truth_triangles"] = r.truthTriangles;
  j["options"] = {{"max_distance", o.maxDistance},         {"coverage_radius", o.coverageRadius},
                  {"sample_spacing", o.sampleSpacing},     {"seed", o.seed},
                  {"wall_max_tilt_deg", o.wallMaxTiltDeg}, {"wall_z", {o.wallMinZ, o.wallMaxZ}},
                  {"floor_max_tilt_deg", o.floorMaxTiltDeg}, {"floor_max_z", o.floorMaxZ},
                  {"free_probe", o.freeProbe},             {"band_height", o.bandHeight},
                  {"laser_height", o.laserHeight},
                  {"laser_band", o.laserBand}};
  const DistanceStats& d = r.distance;
  j["distance"] = {{"unit", "m"},
                   {"count", d.count},
                   {"inliers", d.inliers},
                   {"outliers", d.outliers},
                   {"outlier_share", d.outlierShare},
                   {"rms", d.rms},
                   {"mean", d.mean},
                   {"median", d.median},
                   {"p95", d.p95},
                   {"max", d.max},
                   {"rms_all", d.rmsAll},
                   {"max_all", d.maxAll},
                   {"within_1cm", d.within1cm},
                   {"within_2cm", d.within2cm},
                   {"within_5cm", d.within5cm}};
  auto cov = [](const CoverageStats& c) {
    json j{{"samples", c.samples}, {"covered", c.covered}, {"share", c.share}, {"area_m2", c.area},
           {"hidden", c.hidden}};
    if (!c.bands.empty()) {
      json bands = json::array();
      for (const CoverageStats::Band& b : c.bands)
        bands.push_back({{"z_min", b.zMin}, {"z_max", b.zMax}, {"samples", b.samples}, {"covered", b.covered},
                         {"share", b.share}});
      j["bands"] = std::move(bands);
    }
    return j;
  };
  j["coverage"] = {{"walls", cov(r.walls)}, {"floor", cov(r.floor)}};
  auto laser = [](const std::optional<LaserHeightStats>& l) {
    if (!l) return json(nullptr);
    return json{{"band_points", l->band}, {"on_occupied", l->onOccupied}, {"share", l->share}};
  };
  j["laser_height"] = {{"map_grid", laser(r.laserMapGrid)}, {"truth_grid", laser(r.laserTruthGrid)}};
  return j.dump(indent);
}

}  // namespace bsvr::mapping
