// mapping/mapper: the whole mapper on one recording (the paper, IV.D-G) and the map bundle it
// writes. Per frame: decode -> DepthFrame (points, normals, boundary mask) -> floor (robot mode)
// -> ORB features -> superimposition -> fusion into the voxel map. Frames that cannot be used are
// skipped with a warning and counted by reason (unreadable, size mismatch, no depth, failed match,
// no floor for the 3-DOF solve); a recording with no usable frame is an error.
//
// The map bundle (OUT/, written at the end through temporaries, so a cancelled run never leaves a
// half-written bundle):
//   map.json       version, units "m", "z_up": true, colour sources, frame (the grid map's world frame in robot mode,
//                  the first camera's frame in hand-held mode), source recording, parameters, counts
//   cloud.ply      fused voxels: binary, x y z, red green blue, nx ny nz
//   grid.pgm/yaml  the recording's occupancy grid (robot mode)
//   trajectory.txt estimated camera poses (TUM format), one per superimposed frame
//   report.json    per-stage timings, frames used/skipped and why, ATE when ground truth exists,
//                  the share of laser-height points on occupied grid cells (the paper's Fig. 7)
// Checkpoints (OUT/checkpoint/, every checkpointEvery frames): the voxel accumulators, every
// processed frame's pose, the keyframe window and the motion model; resuming rebuilds the keyframes
// from their frames and continues, giving the same map as an uninterrupted run.
#pragma once
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/mapper/PanoramaColouring.h"
#include "bsvr/mapping/mapper/Superimposer.h"
#include "bsvr/mapping/mapper/VoxelMap.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"
#include "bsvr/mapping/rgbd/FloorDetector.h"
#include "bsvr/mapping/rgbd/Recording.h"

namespace bsvr::mapping {

struct MapOptions {
  // Unset: robot mode when the recording has odometry.txt, else hand-held.
  std::optional<SuperimposeMode> mode;
  RecordingOptions recording;
  DepthFrameOptions depth;
  FloorDetectorOptions floor;
  SuperimposeOptions superimpose;  // its mode is set from `mode`
  VoxelMapOptions voxels;
  PanoramaColourOptions panoramas;  // recordings with panoramas.txt and calibration.json
  std::size_t firstFrame = 0, maxFrames = 0;  // 0 = to the end
  std::size_t frameStride = 1;                // every n-th frame (a 30 Hz recording has plenty of overlap)
  std::size_t checkpointEvery = 200;          // frames; 0 = never
  bool resume = false;                        // continue from OUT/checkpoint when there is one
};

struct StageTimes {
  double load = 0, prepare = 0, floor = 0, features = 0, superimpose = 0, fuse = 0;  // seconds, summed
  double total() const { return load + prepare + floor + features + superimpose + fuse; }
};

struct MapReport {
  std::string mode;                 // "robot" | "handheld"
  std::string intrinsicsSource;
  std::size_t frames = 0;           // in the recording (after firstFrame/maxFrames)
  std::size_t used = 0;             // superimposed and fused
  std::map<std::string, std::size_t> skipped;  // reason -> count
  std::size_t noFloor = 0;          // robot mode: frames whose z/pitch/roll came from the prior
  std::size_t keyframes = 0;
  std::map<std::string, std::size_t> guessSources;
  StageTimes times;                 // per stage, summed (decoding overlaps superimposing)
  double frameLoopSeconds = 0;      // wall time of the per-frame loop: frames / this = frames/s
  double wallSeconds = 0;
  std::size_t points = 0;           // in cloud.ply
  ColourSources colours;            // how many points took their colour from a panorama / RGB-D
  double colourSeconds = 0.0;
  // Laser-height check (robot mode with a grid): share of fused points within the band around the
  // laser height whose cell, or a neighbour, is occupied in the grid.
  std::optional<double> laserHeightOnOccupied;
  // Against groundtruth.txt when present: ATE RMSE after rigid alignment, and without alignment.
  std::optional<double> ateRmse, ateRmseUnaligned;
  std::size_t atePairs = 0;
  bool resumed = false;
  bool completed = false;
  std::vector<std::string> warnings;  // the first few skip messages
};

// Runs the mapper; cancel through progress (the checkpoint so far stays, the bundle is not written).
core::Result<MapReport> buildMap(const std::filesystem::path& recording, const std::filesystem::path& outDir,
                                 const MapOptions& options, core::Progress& progress);

}  // namespace bsvr::mapping
