// app: `bsvr markers MAPDIR --recording REC` — the ArUco markers of a recording placed in the map
// frame (mapping/markers), optionally evaluated against the generated building's markers.json; JSON on stdout.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace bsvr::app {

struct MarkersArgs {
  std::filesystem::path mapDir;
  std::filesystem::path recording;
  std::optional<std::filesystem::path> truth;  // BUILDINGDIR/markers.json
  std::optional<std::filesystem::path> out;    // detected.json
  std::string dictionary = "DICT_4X4_50";
  double size = 0.2;                           // metres
  std::string source = "panorama";             // panorama | rgbd | both
  double maxRange = 4.0;
  bool noFloorSnap = false;
  int rgbdStride = 3;
};
int runMarkers(const MarkersArgs& args);

}  // namespace bsvr::app
