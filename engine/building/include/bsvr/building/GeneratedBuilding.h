// engine/building: turns a Description into the ground truth of a drill: a textured mesh (truth.glb),
// the ideal occupancy grid at laser height, the marker poses (markers.json) and room/exit metadata.
// Everything is deterministic for a given description (its seed drives the procedural textures), so
// the mapper and the placement of scanned furniture can be scored against exact numbers.
//
// Mesh nodes (one mesh each, in the building frame): "floor" (z = 0, facing up), "ceiling" (at the
// wall height, facing down: visible from inside, culled from above), "walls" (closed solids with the
// door openings cut, lintels kept), "markers" (ArUco quads at z = 0.001 with a white quiet zone of one
// module around the black square) and "decorations" (posters 2 mm in front of their wall face).
// Grid: cell (0,0) is the lower-left one; occupied where a wall solid cuts the laser plane, free
// inside the building, unknown outside (the outside is flood-filled from the border, doors closed).
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "bsvr/building/Description.h"
#include "bsvr/core/Mesh.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"

namespace bsvr::building {

struct GenerateOptions {
  double gridResolution = 0.05;  // metres per cell
  double laserHeight = 0.25;     // height of the grid's cutting plane above the floor
  int gridMarginCells = 10;      // unknown cells around the building's footprint
  double texelSize = 0.01;       // metres per texel of the floor and wall textures
  double posterTexelSize = 0.005;
  int markerModulePixels = 16;   // texture pixels per ArUco module (cell)
};

struct MarkerTruth {
  int id = 0;
  std::string dictionary = "DICT_4X4_50";
  double sizeM = 0.2;        // black square side
  glm::dvec3 position{0.0};  // centre, building frame
  double yawDeg = 0.0;
  std::string kind;          // "chair" | "table"
};

struct ExitInfo {
  std::string name;
  std::string wall;
  glm::dvec2 position{0.0};  // centre of the opening on the wall's centre line
  glm::dvec2 outward{0.0};   // unit normal pointing out of the building
  double width = 0.0;
  double height = 0.0;
};

struct RoomInfo {
  std::string name;
  std::string kind;
  glm::dvec2 min{0.0}, max{0.0};
  glm::dvec2 centre{0.0};
  double area = 0.0;  // m^2 of free grid cells flood-filled from the centre (clear floor area)
};

struct GeneratedBuilding {
  Description description;
  core::Model truth;
  core::OccupancyGrid grid;
  std::vector<MarkerTruth> markers;
  std::vector<ExitInfo> exits;
  std::vector<RoomInfo> rooms;
  glm::dvec3 boundsMin{0.0}, boundsMax{0.0};  // outer faces of the walls, floor to ceiling
};

// Fails (with the field named) when the building does not close (the outside reaches a room), a
// decoration faces the outside, a marker lies inside a wall, or when progress is cancelled.
core::Result<GeneratedBuilding> generate(const Description& description, const GenerateOptions& options,
                                         core::Progress& progress);

// Writes truth.glb, grid.pgm + grid.yaml, markers.json and building.json (normalised) into outDir.
// All files go to a temporary sibling folder that is renamed onto outDir at the end (replacing an
// old outDir), so a failure or a cancellation leaves nothing half-written.
core::Status writeGenerated(const GeneratedBuilding& building, const std::filesystem::path& outDir);
core::Status writeGenerated(const GeneratedBuilding& building, const std::filesystem::path& outDir,
                            core::Progress& progress);

// markers.json text: {"markers":[{"id":3,"dictionary":"DICT_4X4_50","size_m":0.2,
// "position":[x,y,z],"yaw_deg":θ,"kind":"chair"}, ...]}.
std::string markersJson(const std::vector<MarkerTruth>& markers);

// The ArUco marker image with its white quiet zone (one module each side): grey, square,
// (markerModules + 2) * modulePixels on a side. Empty when the dictionary or id is unknown.
core::ImageU8 markerImage(const std::string& dictionary, int id, int modulePixels);
// Modules across the black square of a dictionary's markers (6 for 4x4: border + 4 bits + border).
int markerModules(const std::string& dictionary);

}  // namespace bsvr::building
