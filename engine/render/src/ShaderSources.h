// engine/render (private): the GLSL sources of shaders/, embedded at build time by EmbedShaders.cmake.
#pragma once
#include <string_view>

namespace bsvr::render {
// The text of shaders/<name> (e.g. "mesh.vert"), empty when there is no such shader.
std::string_view shaderSource(std::string_view name);
}  // namespace bsvr::render
