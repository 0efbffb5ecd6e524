// engine/io (private): glTF is +Y up (+Z forward), bsvr's world is +Z up. The conversion is a
// rotation of +90 degrees about x, (x, y, z)_glTF -> (x, -z, y)_bsvr, the same one Blender applies.
// It is applied to the scene's root nodes only, so mesh data stays as stored, and it is exact (its
// entries are 0 and +-1), so write -> read returns the model's transforms bit for bit.
#pragma once
#include <glm/mat4x4.hpp>

namespace bsvr::io::detail {

inline glm::mat4 zUpFromYUp() {
  glm::mat4 m(1.0f);
  m[1] = glm::vec4(0.0f, 0.0f, 1.0f, 0.0f);   // glTF +y (up) -> +z
  m[2] = glm::vec4(0.0f, -1.0f, 0.0f, 0.0f);  // glTF +z (forward) -> -y
  return m;
}

inline glm::mat4 yUpFromZUp() {
  glm::mat4 m(1.0f);
  m[1] = glm::vec4(0.0f, 0.0f, -1.0f, 0.0f);
  m[2] = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);
  return m;
}

}  // namespace bsvr::io::detail
