// engine/io: ROS map_server occupancy maps: a YAML file naming a PGM image plus its metadata.
// Pixel value v becomes p = (255 - v) / 255 (or v / 255 with negate), stored in the grid as
// log-odds. Image row 0 is the top of the map, grid row 0 is the bottom (the origin is the
// lower-left pixel), so rows are flipped on the way in and out.
#pragma once
#include <filesystem>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

enum class MapMode { Trinary, Scale, Raw };

struct MapMetadata {
  double resolution = 0.05;                  // metres per cell
  double originX = 0, originY = 0, originYaw = 0;  // pose of the lower-left pixel
  bool negate = false;
  double occupiedThresh = 0.65;
  double freeThresh = 0.196;
  MapMode mode = MapMode::Trinary;
};

core::Result<core::OccupancyGrid> readMapYaml(const std::filesystem::path& yaml);
// Reads the YAML fields only (image path resolved relative to the YAML file).
core::Result<MapMetadata> readMapMetadata(const std::filesystem::path& yaml,
                                          std::filesystem::path* image = nullptr);
// P2 (ASCII) or P5 (binary) PGM with maxval <= 255.
core::Result<core::OccupancyGrid> readPgmGrid(const std::filesystem::path& pgm, const MapMetadata& meta);
// Writes the YAML and a trinary P5 PGM with the same stem beside it (0 occupied, 254 free,
// 205 unknown), both via temporaries. The grid's thresholds are written; when 205 would not read back
// as unknown under them, the unknown grey is the middle of the threshold band instead.
core::Status writeMapYaml(const core::OccupancyGrid& grid, const std::filesystem::path& yaml);

}  // namespace bsvr::io
