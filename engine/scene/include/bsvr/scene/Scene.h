// engine/scene: scene.json — a map bundle plus the operation targets placed in it, the input of the
// simulation (physics, hazards, crowd) and of `bsvr render scene.json`.
//
// scene.json (version 1; metres, z up, the map bundle's frame):
//   {"version": 1, "units": "m", "z_up": true,
//    "map": "../map",                           the bundle folder, relative to scene.json's folder
//    "targets": [{"id": "chair_3", "marker": 3, "name": "chair",
//                 "model": "../models/chair.glb", relative to scene.json's folder
//                 "units": "m", "scale": 1, "up_axis": "z", "origin": "base_centre", "yaw_offset_deg": 0,
//                 "position": [x, y, z],        the model's origin (base centre) in the map frame
//                 "yaw_deg": 30.0,              about z, from the map's +x
//                 "size_m": [w, d, h], "mass_kg": 7.5, "volume_m3": 0.05,
//                 "friction": 0.5, "restitution": 0.1, "combustible": false, "material": "wood",
//                 "source": "panorama",         panorama | rgbd | manual: where the pose came from
//                 "observations": 4}]}
// Placing: a detected marker's pose gives the target's position (the marker centre) and yaw (the
// marker's +x axis projected on the floor); the model stands upright whatever the marker's tilt.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/scene/Targets.h"

namespace bsvr::scene {

struct PlacedTarget {
  std::string id;             // unique in the scene: "<name>_<marker>"
  int marker = -1;            // -1: placed by hand
  TargetSpec spec;            // spec.markers holds just this target's marker
  core::Pose pose;            // model frame (after normalisation) in the map frame
  glm::dvec3 size{0.0};
  double massKg = 0.0, volumeM3 = 0.0;
  std::string source = "manual";
  int observations = 0;
};

struct Scene {
  std::filesystem::path mapDir;  // absolute in memory
  std::vector<PlacedTarget> targets;
};

core::Result<Scene> readScene(const std::filesystem::path& path);
// Written through a temporary and renamed; paths relative to the scene file's folder where possible.
core::Status writeScene(const Scene& scene, const std::filesystem::path& path);

struct DetectedMarker {
  int id = 0;
  core::Pose worldFromMarker;  // marker frame (x, y in the marker's plane, z out of it) in the map frame
  std::string source = "panorama";
  int observations = 1;
};

struct PlacementReport {
  std::size_t placed = 0;
  std::vector<int> unknownIds;      // detected, but targets.json has no entry for them
  std::vector<int> notDetected;     // in targets.json, never detected
  std::vector<std::string> warnings;
};

// One target per detected marker that targets.json knows (its model read and normalised to get the
// size and mass). Errors: a model that cannot be read (named), a non-finite marker pose.
core::Result<Scene> placeTargets(const std::filesystem::path& mapDir, const std::vector<DetectedMarker>& markers,
                                 const TargetsFile& targets, PlacementReport& report);

// Yaw (radians, about z) of a marker's +x axis projected on the horizontal plane.
double markerYaw(const core::Pose& worldFromMarker);

}  // namespace bsvr::scene
