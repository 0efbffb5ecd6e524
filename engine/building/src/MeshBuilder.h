// engine/building (private): appends planar rectangles and boxes to a core::Mesh with flat normals and
// planar UVs, so that every generated face has the winding, normal and texture mapping the rest of
// the pipeline expects (front face counter-clockwise seen from outside, glTF UVs with v down).
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "bsvr/core/Mesh.h"

namespace bsvr::building {

// How world positions map to texture coordinates on a face: u = dot(p, right) / size.x and
// v = (top - dot(p, up)) / size.y, where right/up are the face's own axes.
struct UvMapping {
  glm::dvec2 size{1.0, 1.0};  // metres per texture repeat
  double top = 0.0;           // value of dot(p, up) at v = 0
  bool local = false;         // true: u, v in [0, 1] over the rectangle instead (posters, markers)
};

// The rectangle corner + a*right + b*up, a in [0, width], b in [0, height]; its front faces
// right x up. Appends 4 vertices and 2 triangles to the submesh being built (caller sets ranges).
void addRect(core::Mesh& mesh, const glm::dvec3& corner, const glm::dvec3& right, const glm::dvec3& up, double width,
             double height, const UvMapping& uv);

// Axis-aligned box [lo, hi], 6 outward faces, UVs in metres / uvSize.
void addBox(core::Mesh& mesh, const glm::dvec3& lo, const glm::dvec3& hi, double uvSize = 1.0);

// Starts a submesh with `material` covering the indices appended until the next call / finish.
void beginSubmesh(core::Mesh& mesh, int material);
void finishSubmeshes(core::Mesh& mesh);

}  // namespace bsvr::building
