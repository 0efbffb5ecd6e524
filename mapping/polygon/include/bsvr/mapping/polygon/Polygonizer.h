// mapping/polygon: the polygon map — a fused cloud (`bsvr map`'s cloud.ply) simplified into planar
// polygons (walls, floors, ceilings, other flat surfaces) with holes for door and window openings,
// each triangulated and textured from the points' colours, plus a residual cloud of what is not
// planar (furniture, clutter). The map is hybrid: polygons + residual points.
//
// Pipeline (all in the cloud's frame, z up, metres):
//  1. voxel downsample (voxelSize, averaging positions and normals and accumulating second moments);
//     normals are computed by PCA over the 3x3x3 cell neighbourhood when the cloud has none;
//  2. region growing over the hash grid of cells (26-neighbourhood; a cell joins when its normal is
//     within growAngleDeg of the region's plane normal and its centroid within growDistance of it),
//     seeds taken flattest first; the region plane is refitted as it grows;
//  3. least-squares plane per region from the exact moments of its original points; coplanar regions
//     (mergeAngleDeg, mergeDistance) merged;
//  4. every original point goes to the best plane of its own or a neighbouring cell that passes the
//     distance (inlierDistance) and normal (inlierAngleDeg) tests, else to the residual; planes with
//     fewer than minPlanePoints inliers are dropped (their points go to the residual, counted); the
//     residual is averaged per residualVoxelSize voxel (it is what stays a point cloud in the map);
//  5. per plane: inliers rasterised in plane coordinates (cellSize), small gaps closed, split into
//     connected pieces, contours with holes traced and simplified (OpenCV), the polygons triangulated
//     with their holes (VTK's vtkContourTriangulator), a texture baked (mean colour per texel, empty
//     texels filled from coarser levels) — OpenCV and VTK stay private to this module.
// Classes: a plane whose normal is within classTiltDeg of vertical is a floor when its height is at
// most floorMaxZ, a ceiling when at least ceilingMinZ, else other; one within classTiltDeg of
// horizontal is a wall; anything else is other.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/eval/MapEval.h"

namespace bsvr::mapping {

enum class PlaneClass { Floor, Ceiling, Wall, Other };
const char* toString(PlaneClass planeClass);  // "floor", "ceiling", "wall", "other"

struct PolygonOptions {
  // 1. downsample
  double voxelSize = 0.05;          // metres
  // 2. region growing
  double growAngleDeg = 12.0;       // cell normal vs region normal
  double growDistance = 0.03;       // metres, cell centroid to region plane
  std::size_t minRegionCells = 12;  // smaller regions are not planes
  // 3. merge
  double mergeAngleDeg = 4.0;
  double mergeDistance = 0.03;      // metres, each region's centroid to the other's plane
  // 4. assignment
  double inlierDistance = 0.04;     // metres (the fused walls are ~1-1.5 cm thick noise)
  double inlierAngleDeg = 35.0;     // point normal vs plane normal (skipped when the cloud has no normals)
  std::size_t minPlanePoints = 2000;  // original points; fewer: plane dropped (counted)
  // 5. polygons
  double cellSize = 0.02;           // metres, raster cell in plane coordinates
  double closeRadius = 0.04;        // metres, morphological closing of small gaps
  double simplifyTolerance = 0.02;  // metres, approxPolyDP epsilon
  double minPieceArea = 0.05;       // m^2, smaller connected pieces are dropped
  double minHoleArea = 0.01;        // m^2, smaller holes are filled
  // texture
  bool texture = true;              // false: vertex colours (mean colour of the piece) instead
  double texelSize = 0.01;          // metres; coarser when a plane would exceed maxTextureSize
  int maxTextureSize = 2048;        // texels per side
  // classes
  double classTiltDeg = 15.0;
  double floorMaxZ = 0.25, ceilingMinZ = 1.8;  // metres
  // residual
  double residualVoxelSize = 0.05;  // metres; residual points averaged per voxel of this size (0 = all kept)
  int threads = 0;                  // 0 = all hardware threads
};

// One polygon with holes in plane coordinates (s along PolygonPlane::u, t along v). The outer ring is
// counter-clockwise, holes clockwise; no ring self-intersects and every hole lies inside the outer.
struct Polygon2 {
  std::vector<glm::dvec2> outer;
  std::vector<std::vector<glm::dvec2>> holes;
  double area() const;  // outer minus holes, m^2
};

struct PolygonPlane {
  std::string name;               // "wall_003", "floor_000", ... (class + index within the class)
  PlaneClass planeClass = PlaneClass::Other;
  glm::dvec4 plane{0.0};          // (a, b, c, d): a x + b y + c z + d = 0, (a, b, c) unit, facing the observed side
  glm::dvec3 origin{0.0}, u{0.0}, v{0.0};  // frame: x = origin + s u + t v; u x v = normal
  std::vector<Polygon2> polygons;
  core::Mesh mesh;                // triangles in the map frame, textured (or vertex-coloured)
  std::size_t inliers = 0;        // original points assigned to this plane
  double rms = 0.0;               // metres, inliers' distance to the plane
  double area = 0.0;              // m^2, sum of polygon areas
  glm::dvec3 normal() const { return {plane.x, plane.y, plane.z}; }
};

struct StageTime {
  std::string stage;  // "downsample", "normals", "regions", "merge", "assign", "polygons", "total"
  double seconds = 0.0;
};

struct PolygonMap {
  std::vector<PolygonPlane> planes;
  core::PointCloud residual;         // points on no plane, averaged per residualVoxelSize voxel
                                     // (colours/normals as in the input)
  std::size_t residualInputPoints = 0;  // points on no plane, before that averaging
  std::size_t inputPoints = 0;
  std::size_t cells = 0;             // after the downsample
  std::size_t regions = 0;           // grown regions before merging
  std::size_t mergedPlanes = 0;      // after merging, before dropping
  std::size_t droppedPlanes = 0;     // fewer than minPlanePoints inliers, or no polygon piece left
  std::size_t droppedPlanePoints = 0;  // their points, now in the residual
  bool normalsComputed = false;      // the input had no normals; cell normals came from PCA
  std::vector<StageTime> timings;
  PolygonOptions options;

  std::size_t triangleCount() const;
  std::size_t polygonCount() const;
};

// Errors: an empty cloud, a cloud that fails validate(), no planes found at all, cancellation
// ("mapping::polygonize(): cancelled").
core::Result<PolygonMap> polygonize(const core::PointCloud& cloud, const PolygonOptions& options,
                                    core::Progress& progress);

// One root node per plane named after it, holding its mesh, with extras
// {"class":"wall","plane":[a,b,c,d],"points":N,"area_m2":A,"rms_m":r}.
core::Model toModel(const PolygonMap& map);

// polygons.json: counts, timings, parameters and one entry per plane (name, class, plane, inliers,
// area, rms, polygon and hole counts, triangles).
std::string toJson(const PolygonMap& map, int indent = 2);

// Writes MAPDIR/polygons.glb, MAPDIR/residual.ply and MAPDIR/polygons.json (each to a temporary,
// renamed at the end). The folder must exist.
core::Status writePolygonMap(const PolygonMap& map, const std::filesystem::path& mapDir);

// Area-weighted samples over the planes' triangles, about one per spacing^2 (deterministic seed).
std::vector<glm::vec3> samplePolygonSurface(const PolygonMap& map, double spacing, unsigned seed = 1);

struct PolygonEval {
  std::size_t inputPoints = 0;
  std::size_t triangles = 0;
  std::size_t residualPoints = 0;
  double reduction = 0.0;            // inputPoints / (triangles + residualPoints)
  double polygonReduction = 0.0;     // planar points / triangles
  std::size_t samples = 0;
  double sampleSpacing = 0.0;
  DistanceStats surface;             // polygon samples to the truth mesh
  CoverageStats walls, floor;        // truth walls/floor covered by the polygon samples
};

// Measures the polygons against the truth mesh (flattened truth.glb); truthGrid may be null.
core::Result<PolygonEval> evaluatePolygonMap(const PolygonMap& map, const core::Mesh& truth,
                                             const core::OccupancyGrid* truthGrid, double sampleSpacing = 0.015,
                                             const MapEvalOptions& options = {});
std::string toJson(const PolygonEval& eval, int indent = 2);

}  // namespace bsvr::mapping
