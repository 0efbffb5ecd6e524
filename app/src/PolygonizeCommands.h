// app: `bsvr polygonize MAPDIR` — the polygon map of a map bundle (mapping/polygon): reads
// MAPDIR/cloud.ply, writes polygons.glb, residual.ply and polygons.json into MAPDIR (or --out), prints
// a JSON summary; with --truth it also measures the polygons against the building's truth.
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>

namespace bsvr::app {

struct PolygonizeArgs {
  std::filesystem::path mapDir;                 // bundle written by `bsvr map` (cloud.ply)
  std::optional<std::filesystem::path> out;     // output folder, default MAPDIR
  std::optional<std::filesystem::path> truth;   // `bsvr building generate` folder (truth.glb, grid.yaml)
  double voxel = 0.05;                          // m, downsample for plane extraction
  double cell = 0.02;                           // m, polygon raster cell
  double inlierDistance = 0.04;                 // m
  double residualVoxel = 0.05;                  // m, residual averaged per voxel (0 = all points)
  std::size_t minPlanePoints = 2000;
  double texel = 0.01;                          // m
  int maxTexture = 2048;                        // texels per side
  bool noTexture = false;                       // vertex colours instead of baked textures
  double sampleSpacing = 0.02;                  // m, polygon samples for --truth
  int threads = 0;                              // 0 = all
};
int runPolygonize(const PolygonizeArgs& args);

}  // namespace bsvr::app
