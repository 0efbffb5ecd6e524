// engine/building: the hand-editable description of a sample building (building.json) and its
// validation. The description is the single source of truth for the generated ground truth (mesh,
// occupancy grid, marker poses), so it is checked strictly: every error names the file and the field
// ("building.json: walls[2].doors[0]: width 0.0 must be positive"), including doors that do not fit
// in their wall, overlapping doors and duplicate marker ids.
//
// Frame and units: metres, z up, building frame = the frame of the coordinates in the file. Walls are
// straight 2D segments between the centre line end points `from` and `to`, extruded to `height` with
// `thickness`; each end is extended by thickness/2 so that walls meeting at a corner or a T close the
// gap. Doors are openings given by their centre `offset` along the wall (metres from `from`), `width`
// and `height`; the wall above the opening (the lintel) stays. See assets/buildings/README.md.
#pragma once
#include <glm/vec2.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::building {

inline constexpr int kDescriptionVersion = 1;

struct DoorSpec {
  std::string name;      // optional; used for exits and error messages
  double offset = 0.0;   // centre of the opening along the wall, metres from `from`
  double width = 0.9;
  double height = 2.1;
  bool exit = false;     // an exit to the outside (must be in an outer wall)
};

struct WallSpec {
  std::string name;  // unique; decorations refer to it
  glm::dvec2 from{0.0};
  glm::dvec2 to{0.0};
  double thickness = 0.1;
  double height = 2.6;
  std::string paint = "white";  // one of paintNames()
  std::vector<DoorSpec> doors;  // sorted by offset after reading

  double length() const;
};

struct RoomSpec {
  std::string name;  // unique
  std::string kind;  // free text: office, meeting, corridor, store, kitchen, ...
  glm::dvec2 min{0.0};  // axis-aligned interior rectangle (wall centre lines), metres
  glm::dvec2 max{0.0};
};

enum class FurnitureKind { Chair, Table };
std::string_view toString(FurnitureKind kind);

// An ArUco marker lying flat on the floor where a scanned chair/table will be placed.
struct FurnitureSpot {
  int id = 0;  // ArUco id in the description's dictionary
  FurnitureKind kind = FurnitureKind::Chair;
  glm::dvec2 position{0.0};  // marker centre
  double yawDeg = 0.0;       // marker +x axis (the furniture's forward) from the building +x axis
};

enum class WallSide { Left, Right };  // seen walking from `from` to `to`; Left = +90 degrees

// A poster/picture on one face of a wall, textured procedurally from the seed.
struct DecorationSpec {
  std::string name;
  std::string wall;  // WallSpec::name
  WallSide side = WallSide::Left;
  double offset = 0.0;   // centre along the wall, metres from the wall's `from`
  double z = 1.5;        // centre height above the floor
  double width = 0.8;
  double height = 0.6;
  std::string style = "poster";  // one of decorationStyles()
};

struct Description {
  int version = kDescriptionVersion;
  std::string name;
  std::uint64_t seed = 1;         // drives all procedural textures
  double wallHeight = 2.6;        // default for walls without "height"; also the ceiling height
  double wallThickness = 0.1;     // default for walls without "thickness"
  std::string floor = "tiles";    // floor texture: one of floorStyles()
  std::string markerDictionary = "DICT_4X4_50";
  double markerSize = 0.2;        // black square side, metres (the printed quad adds a white border)
  std::vector<WallSpec> walls;
  std::vector<RoomSpec> rooms;
  std::vector<FurnitureSpot> spots;
  std::vector<DecorationSpec> decorations;
};

const std::vector<std::string>& paintNames();        // white, beige, grey, blue, green
const std::vector<std::string>& floorStyles();       // tiles, wood
const std::vector<std::string>& decorationStyles();  // poster, picture, checkerboard, text
const std::vector<std::string>& markerDictionaries();  // DICT_4X4_50 (others may follow)
int dictionarySize(std::string_view dictionary);       // number of ids, 0 when unknown

// Reads `jsonOrDir` (a building.json, or a folder holding one) and validates it.
core::Result<Description> readDescription(const std::filesystem::path& jsonOrDir);
// Same from text; `source` names the text in error messages (usually the file name).
core::Result<Description> parseDescription(std::string_view jsonText, std::string_view source);
// Geometric and referential checks (also run by read/parse): positive sizes, doors inside their wall
// and not overlapping each other or a junction, unique names/ids, references resolve.
core::Status validate(const Description& description, std::string_view source);

// Normalised JSON (every field explicit, doors sorted), which parseDescription reads back equal.
std::string toJson(const Description& description);
core::Status writeDescription(const Description& description, const std::filesystem::path& path);

}  // namespace bsvr::building
