// engine/scene: targets.json — which scanned model stands where which ArUco marker was seen, and the
// physical properties later stages (physics, fire) need. The paper's "operation targets" (section V):
// objects scanned one by one and swapped in for the markers placed in the room before capture.
//
// targets.json (version 1; unknown keys are errors, so a typo never passes silently):
//   {"version": 1,
//    "dictionary": "DICT_4X4_50", "marker_size_m": 0.2,          (optional: what the markers are)
//    "targets": [
//      {"marker": 3,            or "markers": [0, 4, 7]          (one entry may serve several markers)
//       "name": "chair",
//       "model": "models/chair.glb",        relative to the targets.json folder; glTF/GLB, OBJ, PLY, FBX, ...
//       "units": "m",            m | cm | mm | in | ft: the model file's length unit
//       "scale": 1.0,            applied on top of the unit
//       "up_axis": "z",          z | y: the model's up axis as bsvr reads it (glTF is converted to z up on
//                                reading; OBJ/FBX scans are often y up)
//       "origin": "base_centre", base_centre (the model is moved so its bounding box's bottom centre is the
//                                origin) | model (the file's own origin is kept)
//       "yaw_offset_deg": 0,     turns the model about z so that its forward matches the marker's +x axis
//       "mass_kg": 7.5,          or "density_kg_m3": 600 (mass = density x volume)
//       "friction": 0.5, "restitution": 0.1, "combustible": false, "material": "wood"}]}
// Errors name the file and the field (targets[2].units: ...); a model file that does not exist is an
// error naming it; two entries claiming one marker id are an error.
#pragma once
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::scene {

struct PhysicalProperties {
  std::optional<double> massKg;         // exactly one of massKg / densityKgM3 may be set; neither:
  std::optional<double> densityKgM3;    // the default density below
  double friction = 0.5;                // Coulomb coefficient, >= 0
  double restitution = 0.1;             // 0..1
  bool combustible = false;
  std::string material;                 // free text, e.g. "wood", "steel"
  static constexpr double kDefaultDensity = 500.0;  // kg/m^3 (light furniture: wood, upholstery)
};

struct TargetSpec {
  std::vector<int> markers;             // marker ids this entry places
  std::string name;
  std::filesystem::path model;          // absolute (resolved against the targets.json folder)
  std::string units = "m";
  double scale = 1.0;
  char upAxis = 'z';                    // 'z' | 'y'
  bool baseCentreOrigin = true;
  double yawOffsetDeg = 0.0;
  PhysicalProperties physics;
};

struct TargetsFile {
  std::filesystem::path path;
  std::string dictionary;               // "" = not stated
  std::optional<double> markerSizeM;
  std::vector<TargetSpec> targets;

  // The entry that places marker `id`, or nullptr.
  const TargetSpec* find(int id) const;
};

// Metres per unit; nullopt for an unknown unit name.
std::optional<double> unitToMetres(const std::string& units);

core::Result<TargetsFile> readTargets(const std::filesystem::path& path);
// Parses JSON text; `baseDir` resolves relative model paths, `path` names the source in messages.
core::Result<TargetsFile> parseTargets(const std::string& text, const std::filesystem::path& path,
                                       const std::filesystem::path& baseDir);

}  // namespace bsvr::scene
