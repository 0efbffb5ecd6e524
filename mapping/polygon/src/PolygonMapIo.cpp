// The polygon map's outputs (model, JSON, files) and its measurement against a truth mesh.
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <system_error>

#include "bsvr/io/Gltf.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/polygon/Polygonizer.h"

namespace bsvr::mapping {
namespace {

using nlohmann::json;

double round6(double x) { return std::round(x * 1e6) / 1e6; }

json planeArray(const glm::dvec4& p) { return json::array({round6(p.x), round6(p.y), round6(p.z), round6(p.w)}); }

json extrasOf(const PolygonPlane& p) {
  return json{{"class", toString(p.planeClass)},
              {"plane", planeArray(p.plane)},
              {"points", p.inliers},
              {"area_m2", round6(p.area)},
              {"rms_m", round6(p.rms)}};
}

json distanceJson(const DistanceStats& d) {
  return json{{"count", d.count},           {"inliers", d.inliers},     {"outliers", d.outliers},
              {"outlier_share", d.outlierShare}, {"rms_m", d.rms},       {"mean_m", d.mean},
              {"median_m", d.median},       {"p95_m", d.p95},           {"max_m", d.max},
              {"rms_all_m", d.rmsAll},      {"within_1cm", d.within1cm}, {"within_2cm", d.within2cm},
              {"within_5cm", d.within5cm}};
}

json coverageJson(const CoverageStats& c) {
  return json{{"samples", c.samples}, {"covered", c.covered}, {"share", c.share}, {"area_m2", c.area}, {"hidden", c.hidden}};
}

}  // namespace

core::Model toModel(const PolygonMap& map) {
  core::Model model;
  for (const PolygonPlane& p : map.planes) model.addMeshNode(p.mesh, p.name, glm::mat4(1.0f), extrasOf(p).dump());
  return model;
}

std::string toJson(const PolygonMap& map, int indent) {
  const PolygonOptions& o = map.options;
  json j;
  j["input_points"] = map.inputPoints;
  j["cells"] = map.cells;
  j["regions"] = map.regions;
  j["merged_planes"] = map.mergedPlanes;
  j["planes"] = map.planes.size();
  j["dropped_planes"] = map.droppedPlanes;
  j["dropped_plane_points"] = map.droppedPlanePoints;
  j["polygons"] = map.polygonCount();
  j["triangles"] = map.triangleCount();
  j["residual_points"] = map.residual.size();
  j["residual_input_points"] = map.residualInputPoints;
  j["residual_voxel_size"] = o.residualVoxelSize;
  j["normals_computed"] = map.normalsComputed;
  std::size_t planar = 0;
  for (const auto& p : map.planes) planar += p.inliers;
  j["planar_points"] = planar;
  const std::size_t prims = map.triangleCount() + map.residual.size();
  j["reduction"] = prims > 0 ? static_cast<double>(map.inputPoints) / static_cast<double>(prims) : 0.0;
  json classes = json::object();
  for (const auto& p : map.planes) {
    json& c = classes[toString(p.planeClass)];
    if (c.is_null()) c = json{{"planes", 0}, {"area_m2", 0.0}, {"points", 0}};
    c["planes"] = c["planes"].get<int>() + 1;
    c["area_m2"] = round6(c["area_m2"].get<double>() + p.area);
    c["points"] = c["points"].get<std::size_t>() + p.inliers;
  }
  j["classes"] = classes;
  json timings = json::object();
  for (const auto& t : map.timings) timings[t.stage] = round6(t.seconds);
  j["timings_s"] = timings;
  j["parameters"] = json{{"voxel_size", o.voxelSize},           {"grow_angle_deg", o.growAngleDeg},
                         {"grow_distance", o.growDistance},     {"min_region_cells", o.minRegionCells},
                         {"merge_angle_deg", o.mergeAngleDeg},  {"merge_distance", o.mergeDistance},
                         {"inlier_distance", o.inlierDistance}, {"inlier_angle_deg", o.inlierAngleDeg},
                         {"min_plane_points", o.minPlanePoints}, {"cell_size", o.cellSize},
                         {"close_radius", o.closeRadius},       {"simplify_tolerance", o.simplifyTolerance},
                         {"min_piece_area", o.minPieceArea},    {"min_hole_area", o.minHoleArea},
                         {"texture", o.texture},                {"texel_size", o.texelSize},
                         {"max_texture_size", o.maxTextureSize}, {"class_tilt_deg", o.classTiltDeg},
                         {"floor_max_z", o.floorMaxZ},          {"ceiling_min_z", o.ceilingMinZ}};
  json planes = json::array();
  for (const auto& p : map.planes) {
    std::size_t holes = 0;
    for (const auto& poly : p.polygons) holes += poly.holes.size();
    json e = extrasOf(p);
    e["name"] = p.name;
    e["polygons"] = p.polygons.size();
    e["holes"] = holes;
    e["triangles"] = p.mesh.triangleCount();
    planes.push_back(std::move(e));
  }
  j["plane_list"] = std::move(planes);
  return j.dump(indent);
}

core::Status writePolygonMap(const PolygonMap& map, const std::filesystem::path& mapDir) {
  namespace fs = std::filesystem;
  constexpr const char* fn = "mapping::writePolygonMap()";
  std::error_code ec;
  if (!fs::is_directory(mapDir, ec)) return core::fail("{}: {}: not a folder", fn, mapDir.string());
  if (!map.residual.empty()) {
    if (auto st = io::writePly(map.residual, mapDir / "residual.ply"); !st) return core::fail("{}: {}", fn, st.message());
  } else {
    // An empty PLY is still a valid residual: every point was on a plane.
    if (auto st = io::writePly(core::PointCloud{}, mapDir / "residual.ply"); !st) return core::fail("{}: {}", fn, st.message());
  }
  if (auto st = io::writeGltf(toModel(map), mapDir / "polygons.glb"); !st) return core::fail("{}: {}", fn, st.message());
  const fs::path json = mapDir / "polygons.json";
  const fs::path tmp = mapDir / "polygons.json.tmp";
  {
    std::ofstream f(tmp);
    f << toJson(map) << "\n";
    if (!f.good()) return core::fail("{}: {}: write failed", fn, tmp.string());
  }
  fs::rename(tmp, json, ec);
  if (ec) return core::fail("{}: {}: rename failed: {}", fn, json.string(), ec.message());
  return {};
}

std::vector<glm::vec3> samplePolygonSurface(const PolygonMap& map, double spacing, unsigned seed) {
  std::vector<glm::vec3> samples;
  if (!(spacing > 0.0)) return samples;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double perArea = 1.0 / (spacing * spacing);
  for (const auto& p : map.planes) {
    const core::Mesh& m = p.mesh;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
      const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
      const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
      const double expected = area * perArea;
      auto count = static_cast<std::size_t>(expected);
      if (uni(rng) < expected - static_cast<double>(count)) ++count;
      for (std::size_t k = 0; k < count; ++k) {
        double r1 = uni(rng), r2 = uni(rng);
        if (r1 + r2 > 1.0) {
          r1 = 1.0 - r1;
          r2 = 1.0 - r2;
        }
        samples.push_back(glm::vec3(a + r1 * (b - a) + r2 * (c - a)));
      }
    }
  }
  return samples;
}

core::Result<PolygonEval> evaluatePolygonMap(const PolygonMap& map, const core::Mesh& truth,
                                             const core::OccupancyGrid* truthGrid, double sampleSpacing,
                                             const MapEvalOptions& options) {
  constexpr const char* fn = "mapping::evaluatePolygonMap()";
  PolygonEval ev;
  ev.inputPoints = map.inputPoints;
  ev.triangles = map.triangleCount();
  ev.residualPoints = map.residual.size();
  const std::size_t prims = ev.triangles + ev.residualPoints;
  ev.reduction = prims > 0 ? static_cast<double>(ev.inputPoints) / static_cast<double>(prims) : 0.0;
  std::size_t planar = 0;
  for (const auto& p : map.planes) planar += p.inliers;
  ev.polygonReduction = ev.triangles > 0 ? static_cast<double>(planar) / static_cast<double>(ev.triangles) : 0.0;
  ev.sampleSpacing = sampleSpacing;
  core::PointCloud samples;
  samples.positions = samplePolygonSurface(map, sampleSpacing);
  ev.samples = samples.size();
  if (samples.empty()) return core::fail("{}: the polygon map has no surface to sample", fn);
  auto distances = pointToMeshDistances(samples.positions, truth);
  if (!distances) return core::fail("{}: {}", fn, distances.message());
  ev.surface = computeDistanceStats(*distances, options.maxDistance);
  auto walls = evaluateCoverage(truth, samples, SurfaceKind::Wall, truthGrid, options);
  if (!walls) return core::fail("{}: {}", fn, walls.message());
  ev.walls = *walls;
  auto floor = evaluateCoverage(truth, samples, SurfaceKind::Floor, truthGrid, options);
  if (!floor) return core::fail("{}: {}", fn, floor.message());
  ev.floor = *floor;
  return ev;
}

std::string toJson(const PolygonEval& ev, int indent) {
  json j{{"input_points", ev.inputPoints},
         {"triangles", ev.triangles},
         {"residual_points", ev.residualPoints},
         {"reduction", ev.reduction},
         {"planar_points_per_triangle", ev.polygonReduction},
         {"samples", ev.samples},
         {"sample_spacing_m", ev.sampleSpacing},
         {"surface", distanceJson(ev.surface)},
         {"coverage", json{{"walls", coverageJson(ev.walls)}, {"floor", coverageJson(ev.floor)}}}};
  return j.dump(indent);
}

}  // namespace bsvr::mapping
