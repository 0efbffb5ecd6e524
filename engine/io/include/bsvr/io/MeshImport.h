// engine/io: one entry point for every mesh format. glTF goes to readGltf; everything else (OBJ,
// PLY meshes, FBX, COLLADA, STL, ...) goes through assimp, triangulated, with identical vertices
// joined and smooth normals generated where the file has none.
#pragma once
#include <filesystem>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/Result.h"

namespace bsvr::io {

core::Result<core::Model> readMesh(const std::filesystem::path& path);

}  // namespace bsvr::io
