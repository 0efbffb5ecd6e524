// engine/io: reading and writing 8-bit colour images and 16-bit depth PNGs (through OpenCV's
// codecs, kept private to this module). Pixels come back in core's layout: RGB8, RGBA8 when the file
// has alpha, or one grey channel; OpenCV's BGR order never leaves this module.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "bsvr/core/Image.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

// 8-bit PNG/JPEG/... -> grey (1), RGB (3) or RGBA (4). 16-bit files are scaled down to 8 bits.
core::Result<core::ImageU8> readImage(const std::filesystem::path& path);
// Same as readImage, from encoded bytes in memory; `what` names the source in error messages
// (e.g. "chair.glb: texture image 0").
core::Result<core::ImageU8> decodeImage(const std::vector<std::uint8_t>& bytes, std::string_view what);
// Writes 1, 3 or 4 channel images as PNG (via a temporary file, renamed at the end).
core::Status writePng(const core::ImageU8& image, const std::filesystem::path& path);
core::Result<std::vector<std::uint8_t>> encodePng(const core::ImageU8& image);

// A 16-bit single-channel PNG (TUM/Kinect depth). Any other format is an error.
core::Result<core::DepthImage16> readDepthPng(const std::filesystem::path& path,
                                              double unitsPerMetre = 5000.0);
core::Status writeDepthPng(const core::DepthImage16& depth, const std::filesystem::path& path);

}  // namespace bsvr::io
