// engine/crowd: the walkable space of a 3D map as a navigation mesh (Recast), with path queries (Detour)
// and its walkable area as plain 2D polygons per level, so the crowd model can run on a scanned map.
// Input is any triangle soup in the bsvr frame (metres, z up): a map bundle's polygons.glb (floor +
// walls) or a generated building's truth mesh. Recast works y-up; the conversion stays inside NavMesh.cpp
// and every coordinate in this header is bsvr's (x, y, z up). The defaults follow Habitat-Sim's
// NavMeshSettings (cell 0.05 m, agent height 1.5 m, climb 0.2 m, slope 45 deg) with the agent
// radius 0.2 m; the rest are Recast demo values. The mesh is one Detour tile; detourData() hands its
// binary out so a peer (DetourCrowd in bench/) can run on exactly the same mesh.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/Result.h"
#include "bsvr/crowd/FloorPlan.h"

namespace bsvr::crowd {

struct NavMeshOptions {
  double cellSize = 0.05;         // horizontal voxel size, m
  double cellHeight = 0.05;       // vertical voxel size, m (Habitat: 0.2; finer keeps 0.2 m climbs exact)
  double agentRadius = 0.2;       // walkable area is eroded by this, so paths keep it from walls
  double agentHeight = 1.5;       // minimum clearance under ceilings, lintels, tables
  double agentMaxClimb = 0.2;     // step height that is still walkable
  double agentMaxSlopeDeg = 45.0;
  double regionMinSize = 20.0;    // cells (squared: area): smaller islands are dropped (Habitat: 20)
  double regionMergeSize = 20.0;  // cells (squared): smaller regions are merged into neighbours
  double edgeMaxLen = 12.0;       // m, longest contour edge
  double edgeMaxError = 1.3;      // cells, contour simplification
  int vertsPerPoly = 6;
  double detailSampleDist = 6.0;       // cells (times cellSize), detail mesh sampling
  double detailSampleMaxError = 1.0;   // cells (times cellHeight)
  bool filterLowHangingObstacles = true;
  bool filterLedgeSpans = true;
  bool filterWalkableLowHeightSpans = true;
  // Optional build box (bsvr frame); default: the input's bounds.
  std::optional<glm::dvec3> boundsMin;
  std::optional<glm::dvec3> boundsMax;
};

// One level's walkable area: simple rings (counter-clockwise outer, clockwise holes seen from +z) in
// the x-y plane, at the level's mean height z.
struct WalkableLevel {
  double z = 0.0;
  std::vector<WalkableArea> regions;
  double area() const;  // outer areas minus holes, m^2
};

struct NavMeshStats {
  int polygons = 0;
  int vertices = 0;
  int detailTriangles = 0;
  double buildSeconds = 0.0;
  glm::dvec3 boundsMin{0.0}, boundsMax{0.0};  // of the walkable polygons
};

// Queries are const and may be called from several threads (one Detour query object, behind a mutex).
class NavMesh {
 public:
  NavMesh();
  ~NavMesh();
  NavMesh(NavMesh&&) noexcept;
  NavMesh& operator=(NavMesh&&) noexcept;
  NavMesh(const NavMesh&) = delete;
  NavMesh& operator=(const NavMesh&) = delete;

  // The point of the navmesh nearest to p within a box of half-extents `searchExtent` (none: nothing there).
  std::optional<glm::dvec3> nearestPoint(const glm::dvec3& p, const glm::dvec3& searchExtent = {0.5, 0.5, 1.0}) const;
  // Shortest path (Detour A* over polygons + string pulling) as corner points from `from` to `to`, both
  // snapped to the mesh first. Fails, naming the end, when an end is off the mesh (more than
  // searchExtent away) or when `to` cannot be reached from `from`.
  core::Result<std::vector<glm::dvec3>> findPath(const glm::dvec3& from, const glm::dvec3& to,
                                                  const glm::dvec3& searchExtent = {0.5, 0.5, 1.0}) const;
  // Length of findPath's polyline; fails as findPath does.
  core::Result<double> pathDistance(const glm::dvec3& from, const glm::dvec3& to) const;
  static double pathLength(const std::vector<glm::dvec3>& path);

  // The convex navmesh polygons (bsvr frame, counter-clockwise from +z) and the detail triangles.
  std::vector<std::vector<glm::dvec3>> polygons() const;
  std::vector<glm::dvec3> detailTriangles() const;  // 3 points per triangle
  // Number of connected components (polygons linked through shared edges).
  int componentCount() const;
  // Total walkable area, m^2, projected on the x-y plane.
  double area() const;
  // The walkable area merged per level: polygons are grouped into levels by height (a gap of at least
  // levelGap between consecutive polygon heights starts a new level) and their outer boundary edges are
  // chained into outer loops and holes.
  std::vector<WalkableLevel> walkableLevels(double levelGap = 1.0) const;

  const NavMeshOptions& options() const;
  const NavMeshStats& stats() const;
  // Detour's navmesh data for a single tile (dtCreateNavMeshData's output; load it with
  // dtNavMesh::init(data, size, DT_TILE_FREE_DATA) after copying into dtAlloc'ed memory). Coordinates
  // in it are Recast's y-up frame: (x, z, -y) of bsvr.
  const std::vector<std::uint8_t>& detourData() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
  friend core::Result<NavMesh> buildNavMesh(const core::Mesh&, const NavMeshOptions&);
};

// Builds the navmesh. Fails (naming the field) on an empty or invalid mesh, bad options (non-positive
// sizes, slope outside (0, 90)), a mesh with no walkable surface after erosion, or a mesh too large for
// one Detour tile (more than 65535 cells across or vertices).
core::Result<NavMesh> buildNavMesh(const core::Mesh& walkableGeometry, const NavMeshOptions& options = {});

// The navmesh's walkable area as a floor plan (level ids 0, 1, ... from the lowest, as walkableLevels()
// groups them), so the crowd model runs on a scanned map. Each exit goes to the level whose walkable
// area contains or is nearest to its centroid. The result is validated (validateFloorPlan). For the
// crowd model build the navmesh with agentRadius = 0: the model keeps its own agents' radius from the
// walls, and an eroded area would keep them twice as far. Without erosion the tops of walls are walkable
// strips too: cap the build box (boundsMax.z) below them, e.g. floor + 2 m, or they become extra levels.
core::Result<FloorPlan> floorPlanFromNavMesh(const NavMesh& navMesh, std::vector<Exit> exits = {},
                                             double levelGap = 1.0, std::string name = "navmesh");

// bsvr frame <-> Recast frame (y up), for code that reads detourData().
inline glm::dvec3 toRecast(const glm::dvec3& p) { return {p.x, p.z, -p.y}; }
inline glm::dvec3 fromRecast(const glm::dvec3& r) { return {r.x, -r.z, r.y}; }

}  // namespace bsvr::crowd
