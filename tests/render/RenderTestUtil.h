// Helpers shared by the render tests: small synthetic meshes and pixel predicates.
#pragma once
#include <glm/vec3.hpp>

#include <bsvr/core/Image.h>
#include <bsvr/core/Mesh.h>

#include <cstdint>

namespace bsvr::render::testutil {

// A quad with corners a, b, c, d (counter-clockwise seen from the front), UVs in glTF convention:
// a = (0,1) bottom-left, b = (1,1), c = (1,0), d = (0,0) top-left.
inline core::Mesh quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec4 color = glm::vec4(1),
                       bool doubleSided = false) {
  core::Mesh m;
  m.name = "quad";
  m.positions = {a, b, c, d};
  m.uvs = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
  m.indices = {0, 1, 2, 0, 2, 3};
  core::Material mat;
  mat.baseColor = color;
  mat.doubleSided = doubleSided;
  m.materials.push_back(mat);
  m.computeNormals();
  return m;
}

struct Rgb {
  int r, g, b;
};
inline Rgb px(const core::ImageU8& img, int x, int y) {
  return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)};
}
inline bool isRed(Rgb c) { return c.r > 80 && c.g < 30 && c.b < 30; }
inline bool isGreen(Rgb c) { return c.g > 80 && c.r < 30 && c.b < 30; }
inline bool isBlue(Rgb c) { return c.b > 80 && c.r < 30 && c.g < 30; }
inline bool isBlack(Rgb c) { return c.r < 8 && c.g < 8 && c.b < 8; }

}  // namespace bsvr::render::testutil
