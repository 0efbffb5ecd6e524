// engine/building: procedural stand-ins for the scanned furniture: a chair (seat, back, four legs)
// and a table (top, four legs) as core::Model with coloured materials. Base at z = 0, centred on the
// origin in x/y, +x forward (a person sitting on the chair faces +x; the back is at -x), metres.
// assets/models/{chair,table}.glb are writeSampleModels() output with default options; the tests
// regenerate them and compare bytes, so the output must stay deterministic.
#pragma once
#include <glm/vec4.hpp>

#include <filesystem>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/Result.h"

namespace bsvr::building {

struct ModelOptions {
  // Chair.
  double seatHeight = 0.45;  // top of the seat above the floor
  double seatWidth = 0.44;   // along y
  double seatDepth = 0.42;   // along x
  double seatThickness = 0.04;
  double backHeight = 0.42;  // above the seat top
  double backThickness = 0.03;
  double chairLegSize = 0.035;
  // Table.
  double tableHeight = 0.75;  // top surface above the floor
  double tableLength = 1.20;  // along x
  double tableWidth = 0.70;   // along y
  double topThickness = 0.03;
  double tableLegSize = 0.05;
  double legInset = 0.05;  // from the top's edges to the legs' outer faces
  // Linear RGBA base colours.
  glm::vec4 woodColor{0.55f, 0.36f, 0.20f, 1.0f};
  glm::vec4 fabricColor{0.10f, 0.22f, 0.45f, 1.0f};
  glm::vec4 metalColor{0.25f, 0.25f, 0.27f, 1.0f};
};

core::Model makeChair(const ModelOptions& options = {});
core::Model makeTable(const ModelOptions& options = {});

// Writes dir/chair.glb and dir/table.glb (default options); creates dir if needed.
core::Status writeSampleModels(const std::filesystem::path& dir);

}  // namespace bsvr::building
