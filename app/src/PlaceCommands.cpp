// app: `bsvr place MAPDIR --recording REC --targets targets.json --out scene.json` — the paper's
// operation targets (section V): the ArUco markers seen in the recording's panoramas (or RGB-D frames)
// are located in the map (mapping/markers) and each is replaced by the scanned model targets.json
// names for it (engine/scene), written as scene.json.
#include <glm/gtc/constants.hpp>

#include <cstdio>

#include "Commands.h"
#include "bsvr/core/Progress.h"
#include "bsvr/mapping/markers/MarkerMap.h"
#include "bsvr/scene/Scene.h"
#include "bsvr/scene/Targets.h"

namespace bsvr::app {
namespace fs = std::filesystem;

namespace {
std::string idList(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}
}  // namespace

int runPlace(const PlaceArgs& args) {
  // targets.json first: a typo there should not cost a detection run.
  auto targets = scene::readTargets(args.targets);
  if (!targets) return error(targets.message());
  std::error_code ec;
  if (!fs::is_directory(args.mapDir, ec)) return error("bsvr place: " + args.mapDir.string() + ": no such map folder");

  mapping::MarkerMapOptions options;
  auto source = mapping::parseMarkerSource(args.source);
  if (!source) return error("bsvr place: --source: " + source.message());
  options.source = *source;
  if (!targets->dictionary.empty()) options.detector.dictionary = targets->dictionary;
  if (targets->markerSizeM) options.detector.markerSize = *targets->markerSizeM;
  if (args.dictionary) options.detector.dictionary = *args.dictionary;
  if (args.markerSize) options.detector.markerSize = *args.markerSize;
  options.snapToFloor = !args.noFloorSnap;

  core::ConsoleProgress bar;
  core::CancelOnSignal cancelOnCtrlC(bar);
  auto found = mapping::mapMarkers(args.mapDir, args.recording, options, bar);
  if (!found) return error(found.message());

  std::vector<scene::DetectedMarker> detected;
  for (const mapping::MarkerEstimate& m : found->markers)
    detected.push_back({m.id, m.worldFromMarker, m.source, static_cast<int>(m.observations)});
  scene::PlacementReport report;
  auto placed = scene::placeTargets(args.mapDir, detected, *targets, report);
  if (!placed) return error(placed.message());
  if (core::Status s = scene::writeScene(*placed, args.out); !s) return error(s.message());

  std::printf("bsvr place: %s -> %s: %zu targets placed from %zu markers found (%zu panoramas searched, %zu with "
              "markers; %zu RGB-D frames, %zu with markers) in %.1f s\n",
              args.mapDir.string().c_str(), args.out.string().c_str(), report.placed, found->markers.size(),
              found->panoramas, found->panoramasWithMarkers, found->frames, found->framesWithMarkers, found->seconds);
  for (const scene::PlacedTarget& t : placed->targets) {
    const glm::dvec3 p = t.pose.translation();
    std::printf("  %-10s marker %3d at (%.3f, %.3f, %.3f) m, yaw %7.2f deg, %.1f kg, from %s (%d views)\n", t.id.c_str(),
                t.marker, p.x, p.y, p.z, glm::degrees(scene::markerYaw(t.pose)), t.massKg, t.source.c_str(),
                t.observations);
  }
  for (const std::string& w : found->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (report.placed == 0) return error("bsvr place: no marker of " + args.targets.string() + " was found (ids " +
                                       idList(report.notDetected) + "); scene.json has no targets");
  return 0;
}

}  // namespace bsvr::app
