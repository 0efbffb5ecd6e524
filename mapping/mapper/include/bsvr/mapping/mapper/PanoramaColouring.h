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
#include <utility>
#include <vector>

#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Pose.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/rgbd/Recording.h"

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

// The recording's panoramas placed by a camera trajectory (timestamp, camera optical frame in the
// map frame; sorted by time, e.g. the bundle's trajectory.txt), through the camera and panorama
// mounts. Between the two nearest poses (less than 1 s apart; else the nearest within 0.2 s): when
// the frames have the robot's own base estimate (odometry.txt) the trajectory's correction of that
// estimate is interpolated and applied to the panorama's own estimate (panoramas.txt) — exact while
// the robot turns between frames, and the nearest correction serves up to 1 s before the first or
// after the last pose — else the camera poses themselves are interpolated. Panoramas the trajectory
// does not reach are left out and counted in `outside`.
std::vector<PanoramaView> panoramaViews(const RgbdRecording& recording,
                                       const std::vector<std::pair<double, core::Pose>>& cameraTrajectory,
                                       std::size_t* outside = nullptr);

// Recolours `cloud` in place. Unreadable panoramas are skipped with a warning; fails only when
// cancelled (the cloud is then unchanged).
core::Result<ColourSources> colourFromPanoramas(core::PointCloud& cloud, const std::vector<PanoramaView>& views,
                                               const PanoramaColourOptions& options, core::Progress& progress);

}  // namespace bsvr::mapping
