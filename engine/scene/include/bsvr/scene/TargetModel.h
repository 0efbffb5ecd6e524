// engine/scene: a scanned model made ready to stand in for a marker. Scans come in every unit and
// axis convention with their origin wherever the scanner put it; here they are brought to metres, z
// up, the origin at the bottom centre of the bounding box (so "placed at the marker" means standing
// on the floor over it) and turned by the yaw offset — by one new root node over the file's own node
// tree, so materials, textures and hierarchy are kept as they are.
// Volume (for a mass from a density) is the enclosed volume when the mesh is closed (every edge shared
// by exactly two triangles after joining equal vertex positions), else the bounding box's, and
// `volumeMethod` says which.
#pragma once
#include <glm/vec3.hpp>

#include <cstddef>
#include <string>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/Result.h"
#include "bsvr/scene/Targets.h"

namespace bsvr::scene {

struct PreparedTarget {
  core::Model model;          // normalised as above
  glm::dvec3 size{0.0};       // bounding box extent (m) after normalisation
  double volumeM3 = 0.0;
  std::string volumeMethod;   // "closed mesh" | "bounding box (mesh not closed)"
  double massKg = 0.0;        // given, or density x volume
  std::size_t triangles = 0;
  std::size_t textures = 0;
};

// Reads spec.model (io::readMesh) and normalises it. Errors: the file cannot be read (message names
// it), the model has no triangles, a non-finite or degenerate (zero-size) bounding box.
core::Result<PreparedTarget> prepareTarget(const TargetSpec& spec);
// The same on a model already in memory (the file name is only used in messages).
core::Result<PreparedTarget> prepareTarget(const TargetSpec& spec, core::Model model);

// Enclosed volume of a closed triangle mesh (divergence theorem); nullopt when it is not closed.
std::optional<double> closedMeshVolume(const core::Mesh& mesh);

}  // namespace bsvr::scene
