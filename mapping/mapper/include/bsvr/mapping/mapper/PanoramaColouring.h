// mapping/mapper: colour from the 360-degree panoramas, as the paper does — the RGB-D camera's
// colour is low-resolution and auto-exposed frame by frame, the panoramas are sharp and taken at
// rest. Each fused point is projected into the panoramas taken nearby (their poses from the
// superimposed trajectory and the panorama camera's mount) and takes its colour from the nearest
// panorama that sees it unoccluded; a point no panorama sees keeps its RGB-D colour.
// Occlusion: per panorama, the cloud itself is splatted into an equirectangular range buffer (each
// point covering the pixels its voxel spans at its range); a point is visible when its range is
// within a tolerance of the buffer's nearest range at its pixel.
#pragma once
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"

namespace bsvr::mapping {

struct PanoramaColourOptions {
  bool enabled = true;
  double maxDistance = 5.0;        // metres between the panorama camera and a point it may colour
  int rangeBufferWidth = 1024;     // occlusion buffer (height = width / 2)
  double occlusionTolerance = 0.03;  // metres, plus occlusionRelative * range
  double occlusionRelative = 0.01;
  double pointSize = 0.01;         // metres: the voxel size, for the splat radius
};

struct PanoramaView {
  double timestamp = 0.0;
  std::filesystem::path image;
  core::Pose worldFromPanorama;  // panorama camera frame (x forward, y left, z up) in the map frame
};

struct ColourSources {
  std::size_t fromPanorama = 0, fromRgbd = 0;
  std::size_t panoramasUsed = 0;
  std::vector<std::string> warnings;  // unreadable panoramas (skipped)
};

// Recolours `cloud` in place. Unreadable panoramas are skipped with a warning; fails only when
// cancelled (the cloud is then unchanged).
core::Result<ColourSources> colourFromPanoramas(core::PointCloud& cloud, const std::vector<PanoramaView>& views,
                                               const PanoramaColourOptions& options, core::Progress& progress);

}  // namespace bsvr::mapping
