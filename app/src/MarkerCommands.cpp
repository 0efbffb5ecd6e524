// app: `bsvr markers` — detection, placement and merging of the ArUco markers (mapping/markers), and
// the evaluation against markers.json when --truth is given. Prints one JSON object on stdout.
#include "MarkerCommands.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "Commands.h"
#include "bsvr/core/Progress.h"
#include "bsvr/mapping/markers/MarkerMap.h"

namespace bsvr::app {
namespace {

nlohmann::ordered_json estimateJson(const mapping::MarkerEstimate& e) {
  nlohmann::ordered_json j;
  j["id"] = e.id;
  j["position"] = {e.position.x, e.position.y, e.position.z};
  j["yaw_deg"] = e.yawDeg;
  const glm::dquat q = e.worldFromMarker.rotation();
  j["rotation_xyzw"] = {q.x, q.y, q.z, q.w};
  j["source"] = e.source;
  j["floor_snapped"] = e.floorSnapped;
  j["observations"] = e.observations;
  j["rejected"] = e.rejected;
  j["spread_m"] = e.spread;
  j["yaw_spread_deg"] = e.yawSpreadDeg;
  j["nearest_m"] = e.nearestDistance;
  return j;
}

}  // namespace

int runMarkers(const MarkersArgs& args) {
  auto source = mapping::parseMarkerSource(args.source);
  if (!source) return error("bsvr markers: --source: " + source.message());
  mapping::MarkerMapOptions options;
  options.detector.dictionary = args.dictionary;
  options.detector.markerSize = args.size;
  options.source = *source;
  options.maxRange = args.maxRange;
  options.snapToFloor = !args.noFloorSnap;
  if (args.rgbdStride <= 0) return error("bsvr markers: --rgbd-stride must be positive");
  options.rgbdFrameStride = static_cast<std::size_t>(args.rgbdStride);

  std::vector<mapping::MarkerTruth3D> truth;
  if (args.truth) {
    auto t = mapping::readMarkersJson(*args.truth);
    if (!t) return error("bsvr markers: --truth: " + t.message());
    truth = std::move(t).value();
    for (const auto& m : truth) options.expectedIds.push_back(m.id);
  }

  core::ConsoleProgress progress;
  core::CancelOnSignal onSignal(progress);
  auto result = mapping::mapMarkers(args.mapDir, args.recording, options, progress);
  if (!result) return error(result.message());

  nlohmann::ordered_json j;
  j["source"] = args.source;
  j["dictionary"] = args.dictionary;
  j["marker_size_m"] = args.size;
  j["panoramas"] = result->panoramas;
  j["panoramas_with_markers"] = result->panoramasWithMarkers;
  j["panoramas_outside_trajectory"] = result->panoramasOutside;
  j["frames"] = result->frames;
  j["frames_with_markers"] = result->framesWithMarkers;
  j["detections"] = result->detections;
  j["off_floor_dropped"] = result->offFloor;
  j["seconds"] = result->seconds;
  j["unknown_ids"] = result->unknownIds;
  // Where the unknown ids were seen, so a user can look at those images.
  nlohmann::ordered_json unknown = nlohmann::ordered_json::array();
  for (const auto& o : result->observationsUsed)
    if (std::find(result->unknownIds.begin(), result->unknownIds.end(), o.id) != result->unknownIds.end()) {
      const glm::dvec3 p = o.worldFromMarker.translation();
      unknown.push_back({{"id", o.id}, {"source", mapping::toString(o.source)}, {"timestamp", o.timestamp},
                         {"position", {p.x, p.y, p.z}}, {"distance_m", o.distance}});
    }
  j["unknown_detections"] = unknown;
  j["warnings"] = result->warnings;
  nlohmann::ordered_json markers = nlohmann::ordered_json::array();
  for (const auto& e : result->markers) markers.push_back(estimateJson(e));
  j["markers"] = markers;

  if (args.truth) {
    const auto gridYaml = args.truth->parent_path() / "grid.yaml";
    const std::vector<int> visible = mapping::visibleMarkerIds(
        truth, result->panoramaCameras, options.maxRange,
        std::filesystem::exists(gridYaml) ? std::optional<std::filesystem::path>(gridYaml) : std::nullopt);
    const mapping::MarkerEvaluation ev = mapping::evaluateMarkers(result->markers, truth, visible);
    nlohmann::ordered_json e;
    e["truth"] = args.truth->string();
    e["total"] = ev.total;
    e["found"] = ev.found;
    e["visible"] = ev.visible;
    e["found_visible"] = ev.foundVisible;
    e["detection_rate"] = ev.total ? double(ev.found) / ev.total : 0.0;
    e["detection_rate_visible"] = ev.visible ? double(ev.foundVisible) / ev.visible : 0.0;
    e["false_ids"] = result->unknownIds;
    e["rms_position_m"] = ev.rmsPosition;
    e["max_position_m"] = ev.maxPosition;
    e["rms_yaw_deg"] = ev.rmsYawDeg;
    e["max_yaw_deg"] = ev.maxYawDeg;
    nlohmann::ordered_json per = nlohmann::ordered_json::array();
    for (const auto& en : ev.entries) {
      nlohmann::ordered_json m;
      m["id"] = en.id;
      m["found"] = en.found;
      m["visible"] = en.visible;
      if (en.found) {
        m["position_error_m"] = en.positionError;
        m["horizontal_error_m"] = en.horizontalError;
        m["yaw_error_deg"] = en.yawErrorDeg;
        m["observations"] = en.observations;
      }
      per.push_back(m);
    }
    e["markers"] = per;
    j["evaluation"] = e;
  }

  if (args.out) {
    nlohmann::ordered_json d;
    d["markers"] = markers;
    std::ofstream out(*args.out);
    out << d.dump(2) << "\n";
    if (!out) return error("bsvr markers: --out: " + args.out->string() + ": cannot write");
  }
  std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

}  // namespace bsvr::app
