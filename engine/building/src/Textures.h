// engine/building (private): procedural RGB textures for the floor, ceiling, wall paints and wall
// decorations, and the ArUco marker images. OpenCV does the drawing and stays inside this file's
// implementation; the images come back in core's layout (RGB, top row first).
#pragma once
#include <cstdint>
#include <string>

#include "bsvr/core/Image.h"

namespace bsvr::building {

// Tiles seamlessly in both directions; `widthPx` texels across one period.
core::ImageU8 floorTexture(const std::string& style, std::uint64_t seed, int widthPx, double tileSizePx);
core::ImageU8 ceilingTexture(std::uint64_t seed, int widthPx, double tilePx);
// Tiles horizontally; the bottom `baseboardPx` rows are a skirting board.
core::ImageU8 paintTexture(const std::string& paint, std::uint64_t seed, int widthPx, int heightPx, int baseboardPx);
core::ImageU8 decorationTexture(const std::string& style, std::uint64_t seed, int widthPx, int heightPx);
// Grey ArUco marker with a white border of one module; empty for an unknown dictionary or id.
core::ImageU8 arucoImage(const std::string& dictionary, int id, int modulePixels);

}  // namespace bsvr::building
