// mapping/eval: accuracy and completeness of a map bundle (`bsvr map`) against the building it was
// captured in (`bsvr building generate`: truth.glb, the truth mesh in the building frame, z up, and
// grid.yaml, the ideal occupancy grid). Both are in the same frame (robot-mode maps live in the grid
// map's world frame, which is the building frame), so nothing is aligned here: a map that drifted or
// sits in another frame scores that error, as it should.
//
// Three measures:
//  - cloud-to-mesh distance: for every cloud point the exact distance to the nearest truth triangle
//    (VTK's vtkStaticCellLocator, private to this module). Points farther than maxDistance are
//    outliers: they are counted (and their share reported), and the RMS/mean/median/p95/max are over
//    the inliers; the shares within 1/2/5 cm are over all points. The RMS over all points is there too.
//  - coverage: the truth mesh's wall faces (normal within wallMaxTiltDeg of horizontal, between
//    wallMinZ and wallMaxZ) and floor faces (normal within floorMaxTiltDeg of +z, |z| <= floorMaxZ) are
//    sampled area-weighted at about sampleSpacing (deterministic seed); a sample is covered when a
//    cloud point lies within coverageRadius (nanoflann k-d tree). Faces that no camera inside the
//    building can see (the outer faces of the outer walls, the inside of wall slabs) would never be
//    covered, so with a truth grid a sample only counts when the point freeProbe metres along its
//    normal, or against it (the mesh's winding is not trusted), lies in a Free cell of the truth grid
//    with no Occupied cell on the way there (the sample's own cell excepted);
//    coverage is then "of the surfaces that face the building's free space". Without a truth grid
//    every sample counts.
//  - laser-height agreement (the paper's Fig. 7 check, as MapBuilder's report does it): of the cloud
//    points with |z - laserHeight| < laserBand, the share whose grid cell or one of its 8 neighbours
//    is Occupied — against the bundle's own grid.yaml and against the truth grid.
#pragma once
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Result.h"

namespace bsvr::mapping {

struct MapEvalOptions {
  double maxDistance = 0.2;       // metres; outlier cut of the cloud-to-mesh distance
  double coverageRadius = 0.03;   // metres; a surface sample is covered by a cloud point this close
  double sampleSpacing = 0.02;    // metres; about one sample per sampleSpacing^2 of surface
  std::uint32_t seed = 1;         // surface sampling
  double wallMaxTiltDeg = 10.0;   // wall: |angle(normal, horizontal plane)| <= this
  double wallMinZ = 0.1, wallMaxZ = 2.4;  // metres; wall samples outside are dropped
  double floorMaxTiltDeg = 10.0;  // floor: angle(normal, +z or -z) <= this
  double floorMaxZ = 0.05;        // metres; floor triangles have all vertices within |z| <= this
  double freeProbe = 0.10;        // metres along the normal to the Free-cell test (truth grid)
  double bandHeight = 0.5;        // metres; wall coverage is also reported per band of this height
  bool keepUncovered = false;     // CoverageStats::uncovered gets the counted samples no point covers
  double laserHeight = 0.25, laserBand = 0.04;  // metres
};

// Point-to-mesh distance statistics (metres; shares in 0..1).
struct DistanceStats {
  std::size_t count = 0;          // all points
  std::size_t inliers = 0;        // distance <= maxDistance
  std::size_t outliers = 0;
  double outlierShare = 0.0;
  double rms = 0.0, mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;  // over the inliers
  double rmsAll = 0.0, maxAll = 0.0;                                 // over all points
  double within1cm = 0.0, within2cm = 0.0, within5cm = 0.0;          // shares of all points
};

// median: mean of the two middle values for an even count (numpy); p95: linear interpolation between
// order statistics (numpy's default percentile).
DistanceStats computeDistanceStats(const std::vector<double>& distances, double maxDistance);

struct CoverageStats {
  std::size_t samples = 0;    // counted samples (those facing free space when a truth grid is used)
  std::size_t covered = 0;
  double share = 0.0;         // covered / samples (0 when there are none)
  double area = 0.0;          // m^2 of the selected faces, before the free-space test
  std::size_t hidden = 0;     // samples dropped by the free-space test
  // Walls only: the counted samples split into height bands of MapEvalOptions::bandHeight from
  // wallMinZ up (where the map is thin: the upper walls, seen only from far, or the lower ones).
  struct Band {
    double zMin = 0.0, zMax = 0.0;
    std::size_t samples = 0, covered = 0;
    double share = 0.0;
  };
  std::vector<Band> bands;
  std::vector<glm::vec3> uncovered;  // with MapEvalOptions::keepUncovered: where the map is missing
};

struct LaserHeightStats {
  std::size_t band = 0;       // cloud points in the height band
  std::size_t onOccupied = 0;
  double share = 0.0;         // onOccupied / band (0 when band is 0)
};

struct MapEvalResult {
  std::filesystem::path mapDir, truthDir;  // empty when evaluateMap was called on data
  std::size_t cloudPoints = 0, truthTriangles = 0;
  MapEvalOptions options;
  DistanceStats distance;
  CoverageStats walls, floor;
  std::optional<LaserHeightStats> laserMapGrid;    // when the bundle has a grid
  std::optional<LaserHeightStats> laserTruthGrid;  // when a truth grid is given
};

// Exact distance from each point to the nearest triangle of `truth` (positions + indices, in one
// frame: pass Model::flatten()). Errors: a mesh with no triangles, a non-finite vertex.
core::Result<std::vector<double>> pointToMeshDistances(const std::vector<glm::vec3>& points, const core::Mesh& truth);

enum class SurfaceKind { Wall, Floor };

// Coverage of the truth's wall or floor faces by `cloud`; truthGrid may be null (no free-space test).
core::Result<CoverageStats> evaluateCoverage(const core::Mesh& truth, const core::PointCloud& cloud, SurfaceKind kind,
                                             const core::OccupancyGrid* truthGrid, const MapEvalOptions& options = {});

LaserHeightStats laserHeightAgreement(const core::PointCloud& cloud, const core::OccupancyGrid& grid,
                                      const MapEvalOptions& options = {});

// All measures on data already loaded; mapGrid and truthGrid may be null. Errors: an empty cloud, a
// non-finite point, a truth mesh with no triangles.
core::Result<MapEvalResult> evaluateMap(const core::PointCloud& cloud, const core::Mesh& truth,
                                        const core::OccupancyGrid* mapGrid, const core::OccupancyGrid* truthGrid,
                                        const MapEvalOptions& options = {});

// Reads MAPDIR/cloud.ply (required), MAPDIR/grid.yaml (optional), TRUTHDIR/truth.glb (required,
// flattened to model space) and TRUTHDIR/grid.yaml (optional) and runs evaluateMap. Messages name the
// function and the file.
core::Result<MapEvalResult> evaluateMapFiles(const std::filesystem::path& mapDir, const std::filesystem::path& truthDir,
                                             const MapEvalOptions& options = {});

// The JSON the CLI prints: {"map","truth","cloud_points","truth_triangles","options",
// "distance":{...},"coverage":{"walls":{...},"floor":{...}},"laser_height":{"map_grid","truth_grid"}}.
std::string toJson(const MapEvalResult& result, int indent = 2);

}  // namespace bsvr::mapping
