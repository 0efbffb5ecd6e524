// engine/io: glTF 2.0 models (.gltf JSON with external or embedded buffers/images, and binary .glb).
// Reading keeps the static geometry (triangles; strips and fans are converted, points and lines are
// skipped with a warning), pbrMetallicRoughness materials with the base colour texture, the node
// tree (TRS or matrix), node names and extras. Skins, morph targets and animations are ignored.
// All primitives of one glTF mesh become Submeshes of one core::Mesh (primitives sharing vertex
// accessors share vertices). Meshes always come back with normals (smooth ones computed where the file
// has none), Node::extrasJson as compact JSON with sorted keys, and Texture::name from the image's or
// texture's name ("" when neither has one).
// Axes: glTF is +Y up, bsvr is +Z up. Reading rotates the scene's root nodes by +90 degrees about x
// ((x, y, z) -> (x, -z, y), as Blender does) and writing undoes it, so files open upright in other
// tools and models come into bsvr upright; the rotation is exact, so round trips are bit-identical.
#pragma once
#include <filesystem>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

core::Result<core::Model> readGltf(const std::filesystem::path& path);

// .glb: one binary file with embedded PNG textures. .gltf: JSON plus "<stem>.bin" and one PNG per
// texture beside it (named after Texture::name, else "<stem>_tex<N>.png"). Each file is written to a
// temporary and renamed, so a failure leaves no partial output.
core::Status writeGltf(const core::Model& model, const std::filesystem::path& path);

}  // namespace bsvr::io
