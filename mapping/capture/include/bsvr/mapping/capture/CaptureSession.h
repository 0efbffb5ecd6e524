// mapping/capture: the ARC's whole data-collection job on any core::RobotPlatform (paper, III and
// IV.A-C), as one call:
//   1. explore: frontier exploration with online grid mapping — each scan pair is aligned to the map
//      built so far (odometry prediction + scan matching) and then integrated (a Hector-style SLAM).
//      Two maps are built from the same poses: the navigation map (walls kept closed, see
//      defaultCaptureMapping()) that is written and planned on, and a sharp matching map (every
//      crossed cell is freed, so noisy endpoints in front of a wall are voted away and walls stay one
//      or two cells thick) that the scan matcher and the localiser align against. A thick wall would
//      leave the matcher indifferent to a shift within its thickness, and the matcher pulls endpoints
//      to wall-cell centres, so a coarse matching grid biases every match by up to half a cell (at 5 cm,
//      ~0.3 deg of yaw against walls 4 m away) — that is how the map drifted; the matching map is finer
//      and keeps each cell's mean beam endpoint, so the matcher (exploration and route-following
//      localiser alike) aligns point-to-line to sub-cell wall positions instead of cell centres;
//      (skipped when CaptureOptions::priorMap is given: steps 3-5 then run on that map);
//   2. the final occupancy grid is written (grid.pgm + grid.yaml);
//   3. localisation on that grid (Monte-Carlo filter + scan matcher) from the pose where exploration
//      ended;
//   4. the route graph and the route (Steps 1-7, the reverse pass included) from the robot's position;
//   5. the robot follows the route under the platform's limits, localising at the scan rate, and the
//      recording is written frame by frame (RGB-D, scans, panoramas every N metres and at each route
//      node, estimated and — where the platform knows it — true poses).
// The map frame is the frame of `initialPose`: a session told where the robot starts (e.g. an
// operator placing it on a known spot) maps in that frame; with the identity it maps in the robot's
// starting frame. Cancelling (Progress::cancel) stops at the next control step and leaves the
// recording complete up to the last frame written (recording.json then says "completed": false).
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"
#include "bsvr/mapping/capture/Navigation.h"
#include "bsvr/mapping/grid/GridMapper.h"
#include "bsvr/mapping/grid/Localizer.h"
#include "bsvr/mapping/route/RouteGraph.h"

namespace bsvr::mapping {

inline GridMapperOptions defaultCaptureMapping() {
  GridMapperOptions m;
  m.freeStopShort = 0.1;  // beams grazing a wall must not punch holes into it
  return m;
}

// Online mapping while exploring.
inline GridMapperOptions defaultMatchMapping() {
  GridMapperOptions m;
  m.resolution = 0.02;  // the matcher's quantisation bias is up to half a cell
  // Mean endpoint per wall cell: the matcher measures to these sub-cell wall lines, not to centres.
  m.trackHitMeans = true;
  return m;
}

struct SlamOptions {
  // The matching map: GridMapper options and the occupancy probability a cell needs to count as a
  // wall for the matcher (only cells whose hits clearly outweigh the beams through them).
  GridMapperOptions matchMapping = defaultMatchMapping();  // freeStopShort 0: every crossed cell is freed
  double matchOccupiedThresh = 0.8;
  // A match is accepted when at least this share (and count) of the endpoints lie near a known wall;
  // new space seen through a door lowers the share, so it is lower than the localiser's.
  double minInlierShare = 0.35;
  int minInliers = 150;
  // Scans are integrated only after an accepted match, and only once the robot has moved or turned
  // this much since the last integrated one (repeated scans from one pose would reinforce its error).
  double integrateDistance = 0.05;                 // metres
  double integrateYaw = 2.0 * 3.14159265358979 / 180.0;  // radians
  // After this long without an accepted match scans are integrated at the odometry pose anyway, so
  // that exploration can go on where the map has too little to match against.
  double maxUnmatchedSeconds = 3.0;
};

// Nodding the RGB-D camera while following the route, where the platform has a tilt unit: a camera
// 0.55 m up, pitched 10 degrees down, never sees a wall above ~1.5 m within the mapper's fusion range,
// so the tilt sweeps between `low` and `high` (radians from the calibrated mount, + up; clamped to
// the unit's travel) as a triangle wave of `period` seconds. The mapper solves each frame's tilt
// from the recorded reading (camera_tilt.txt).
struct CameraNodOptions {
  bool enabled = true;
  double low = 0.0;
  double high = 45.0 * 3.14159265358979 / 180.0;
  double period = 6.0;  // seconds
};

struct CaptureOptions {
  std::uint64_t seed = 1;           // the localiser's particle filter
  core::Pose initialPose;           // robot base pose at the start, in the map frame
  GridMapperOptions mapping = defaultCaptureMapping();
  LocalizerOptions localization;   // its field also drives the exploration matcher
  SlamOptions slam;
  RouteOptions route;
  FrontierOptions frontier;
  FollowerOptions follower;         // speed limits are also clamped to the platform's calibration
  double controlHz = 30.0;          // drive commands
  double scanHz = 10.0;             // scans: mapping, localisation, recording
  double rgbdHz = 30.0;             // RGB-D frames recorded while following the route
  double panoramaEveryMetres = 2.0; // and one at every route node when panoramaAtNodes
  CameraNodOptions nod;
  bool panoramaAtNodes = true;
  double explorationTimeLimit = 1800.0;  // seconds of platform time
  double captureTimeLimit = 0.0;    // seconds of route following; 0 = the whole route
  double mapRefreshSeconds = 1.0;   // how often exploration rebuilds the matcher's field from the map
  // A map made before (e.g. a previous capture's grid.yaml, or a floor plan's grid): exploration is
  // skipped, the route is planned on it and the robot localises on it. initialPose is then in this
  // map's frame. The localiser matches to its walls' cell faces towards free space (boundaryHitMeans),
  // not to cell centres: on the sample office's own grid that is 0.2-0.4 cm RMS instead of 1.3-1.7.
  std::optional<core::OccupancyGrid> priorMap;
  std::string software = "bsvr";    // written into recording.json
};

struct LocalizationStats {
  std::size_t updates = 0, matched = 0;
  double rmsPosition = 0.0, maxPosition = 0.0;  // metres, against the platform's truth (0 without)
  double rmsYawDeg = 0.0, maxYawDeg = 0.0;
  bool haveTruth = false;
};

struct CaptureSummary {
  double explorationSeconds = 0.0, explorationDistance = 0.0;
  std::size_t frontierGoals = 0;
  LocalizationStats slam;          // pose error while exploring (mapping + matching)
  LocalizationStats localization;  // pose error while following the route
  std::size_t routeNodes = 0, routeA = 0, routeB = 0, routeC = 0;
  double routeLength = 0.0, coverage = 0.0;
  double captureSeconds = 0.0, capturedDistance = 0.0;
  std::size_t rgbdFrames = 0, panoramas = 0, scans = 0;
  double captureWallSeconds = 0.0;  // wall time of step 5 (route following and recording)
  bool explored = false;   // false when a prior map was given
  bool completed = false;  // false when cancelled or stopped by captureTimeLimit
  double wallSeconds = 0.0;
};

core::Result<CaptureSummary> runCapture(core::RobotPlatform& robot, const CaptureOptions& options,
                                        const std::filesystem::path& outDir, core::Progress& progress);

}  // namespace bsvr::mapping
