// engine/io: PLY point clouds (hand-written: Debian has no PLY library). Reads x y z (float or
// double), optional red green blue (uchar, or float 0..1) and nx ny nz; every other vertex property
// is skipped by its declared size, and other elements (faces, ...) are ignored. Binary files are
// read with one block read and decoded in place, so 10 M points take well under two seconds.
#pragma once
#include <filesystem>

#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

enum class PlyEncoding { Ascii, BinaryLittleEndian, BinaryBigEndian };

core::Result<core::PointCloud> readPly(const std::filesystem::path& path);
// Writes float x y z, uchar red green blue and float nx ny nz when present (temporary + rename).
core::Status writePly(const core::PointCloud& cloud, const std::filesystem::path& path,
                      PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

}  // namespace bsvr::io
