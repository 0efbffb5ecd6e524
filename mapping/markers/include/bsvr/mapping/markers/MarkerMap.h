// mapping/markers: the marker map of a recording (paper V.B). Every panorama (placed by the map
// bundle's trajectory.txt through the panorama mount) and/or every RGB-D colour frame (at the
// trajectory's camera pose) is searched for markers; each detection becomes a map-frame pose
// (composeMarkerPose), optionally snapped to the floor plane; detections of one id are merged robustly
// (close views preferred, outliers beyond a few centimetres rejected) into one estimate per id.
// Also: markers.json (the generated building's truth) and the evaluation against it.
#pragma once
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"
#include "bsvr/mapping/markers/MarkerDetector.h"

namespace bsvr::mapping {

enum class MarkerSource { Panorama, Rgbd, Both };
const char* toString(MarkerSource source);  // "panorama", "rgbd", "both"
core::Result<MarkerSource> parseMarkerSource(const std::string& text);

struct MarkerMapOptions {
  MarkerDetectorOptions detector;
  MarkerSource source = MarkerSource::Panorama;
  std::vector<int> expectedIds;  // empty: every id is accepted; else others are reported as unknown
  bool snapToFloor = true;       // markers lie on the floor (z = floorZ in the map frame)
  // With snapToFloor: a detection that does not fit the floor (the snap fails, or its PnP normal is
  // tilted more than maxFloorTiltDeg from up) is not a floor marker — a poster, a misread pattern —
  // and is dropped (counted in offFloor).
  double maxFloorTiltDeg = 30.0;
  double floorZ = 0.0;
  double maxRange = 4.0;            // metres: farther detections are dropped (too few pixels)
  double outlierDistance = 0.05;    // metres from the robust centre: beyond it a detection is rejected
  std::size_t rgbdFrameStride = 3;  // every n-th RGB-D frame is searched (source rgbd / both)
  int threads = 0;                  // 0: hardware concurrency
};

// A detection placed in the map frame (input of the merge).
struct PlacedMarkerObservation {
  int id = -1;
  MarkerSource source = MarkerSource::Panorama;
  double timestamp = 0.0;
  core::Pose worldFromMarker;  // composed (and snapped when enabled and possible)
  bool floorSnapped = false;
  bool offFloor = false;       // snapToFloor asked, but it does not lie on the floor
  double distance = 0.0;       // camera to marker, metres
};

struct MarkerEstimate {
  int id = -1;
  core::Pose worldFromMarker;  // z up, yaw about z when floor-snapped
  glm::dvec3 position{0.0};
  double yawDeg = 0.0;             // marker +x axis from the map +x axis, (-180, 180]
  std::string source;              // "panorama" | "rgbd"
  std::size_t observations = 0;    // detections merged
  std::size_t rejected = 0;        // detections rejected as outliers
  double spread = 0.0;             // metres, RMS of the merged detections about the estimate
  double yawSpreadDeg = 0.0;       // RMS yaw difference of the merged detections
  double nearestDistance = 0.0;    // metres, closest camera that saw it
  bool floorSnapped = false;
};

struct MarkerMapResult {
  std::vector<MarkerEstimate> markers;  // sorted by id; only expected ids when a list was given
  std::vector<int> unknownIds;          // detected ids not in expectedIds (sorted)
  std::size_t panoramas = 0, panoramasWithMarkers = 0, panoramasOutside = 0;  // outside: not on the trajectory
  std::size_t frames = 0, framesWithMarkers = 0;
  std::size_t detections = 0;           // all placed observations
  std::size_t offFloor = 0;             // detections dropped as not lying on the floor
  std::vector<std::string> warnings;    // unreadable images, unknown ids
  std::vector<PlacedMarkerObservation> observationsUsed;  // every placed detection, dropped ones included
  // Map-frame positions of every placed panorama camera, also when only RGB-D frames were searched
  // (visibility checks: "seen from at least one panorama").
  std::vector<glm::dvec3> panoramaCameras;
  double seconds = 0.0;
};

// Merges placed detections per id: median centre, rejection beyond outlierDistance, weights falling
// with the camera distance, circular mean of the yaw. Source is the source of the merged detections
// (panorama preferred when both exist: they are sharper and taken at rest).
std::vector<MarkerEstimate> mergeMarkerObservations(const std::vector<PlacedMarkerObservation>& observations,
                                                    const MarkerMapOptions& options);

// mapDir: a `bsvr map` bundle (trajectory.txt); recordingDir: the `bsvr capture` recording it came
// from (panoramas/, panoramas.txt, calibration.json). Fails on a missing/unreadable trajectory or
// recording, an unknown dictionary, or cancellation; unreadable images are skipped with a warning.
core::Result<MarkerMapResult> mapMarkers(const std::filesystem::path& mapDir, const std::filesystem::path& recordingDir,
                                         const MarkerMapOptions& options, core::Progress& progress);

// --- Evaluation against the truth ---------------------------------------------------------------

struct MarkerTruth3D {
  int id = -1;
  std::string dictionary;
  double sizeM = 0.0;
  glm::dvec3 position{0.0};
  double yawDeg = 0.0;
};
// markers.json as engine/building writes it: {"markers":[{"id","dictionary","size_m","position","yaw_deg",...}]}.
core::Result<std::vector<MarkerTruth3D>> readMarkersJson(const std::filesystem::path& path);

struct MarkerErrorEntry {
  int id = -1;
  bool found = false;
  bool visible = false;          // some panorama had it within range with a clear line of sight
  double positionError = 0.0;    // metres, 3D
  double horizontalError = 0.0;  // metres, in the floor plane
  double yawErrorDeg = 0.0;      // absolute, degrees
  std::size_t observations = 0;
};

struct MarkerEvaluation {
  std::vector<MarkerErrorEntry> entries;  // one per truth marker, sorted by id
  std::size_t total = 0, found = 0, visible = 0, foundVisible = 0;
  std::vector<int> falseIds;  // estimated ids with no truth marker
  double rmsPosition = 0.0, maxPosition = 0.0, rmsYawDeg = 0.0, maxYawDeg = 0.0;
};

// `visibleIds`: the truth ids some panorama could see (empty optional: visibility unknown, every
// marker counts as visible).
MarkerEvaluation evaluateMarkers(const std::vector<MarkerEstimate>& estimates, const std::vector<MarkerTruth3D>& truth,
                                 const std::optional<std::vector<int>>& visibleIds = std::nullopt);

// Truth markers some panorama position could see: within maxRange of the panorama camera, and the
// straight line from camera to marker clear of walls in the grid (grid.yaml next to markers.json;
// occupied cells block it). Without a readable grid, range alone decides.
std::vector<int> visibleMarkerIds(const std::vector<MarkerTruth3D>& truth, const std::vector<glm::dvec3>& panoramaCameras,
                                  double maxRange, const std::optional<std::filesystem::path>& gridYaml);

}  // namespace bsvr::mapping
