#include <gtest/gtest.h>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MeshImport.h"

using namespace bsvr;

TEST(MeshImport, ObjWithMaterialAndTexture) {
  const auto dir = test::scratchDir();
  core::ImageU8 tex(4, 2, 3);
  for (std::size_t i = 0; i < tex.data.size(); ++i) tex.data[i] = static_cast<std::uint8_t>(i * 9);
  ASSERT_TRUE(io::writePng(tex, dir / "tile.png").ok());
  test::writeText(dir / "quad.mtl", "newmtl tileMat\nKd 0.8 0.2 0.1\nd 1.0\nmap_Kd tile.png\n");
  test::writeText(dir / "quad.obj",
                  "mtllib quad.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                  "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl tileMat\nf 1/1/1 2/2/1 3/3/1 4/4/1\n");
  auto m = io::readMesh(dir / "quad.obj");
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->triangleCount(), 2u);
  ASSERT_EQ(m->meshes.size(), 1u);
  const auto& mesh = m->meshes[0];
  EXPECT_EQ(mesh.vertexCount(), 4u);
  ASSERT_EQ(mesh.normals.size(), 4u);
  EXPECT_NEAR(mesh.normals[0].z, 1.0f, 1e-6f);
  ASSERT_EQ(mesh.uvs.size(), 4u);
  // OBJ's v points up; core uses glTF's v-down: vertex (0,0,0) with vt (0,0) has uv (0,1).
  for (std::size_t i = 0; i < 4; ++i)
    if (mesh.positions[i] == glm::vec3(0, 0, 0)) EXPECT_EQ(mesh.uvs[i], glm::vec2(0, 1));
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].name, "tileMat");
  EXPECT_NEAR(mesh.materials[0].baseColor.r, 0.8f, 1e-6f);
  EXPECT_NEAR(mesh.materials[0].baseColor.g, 0.2f, 1e-6f);
  ASSERT_EQ(mesh.materials[0].baseColorTexture, 0);
  ASSERT_EQ(mesh.textures.size(), 1u);
  EXPECT_EQ(mesh.textures[0].image, tex);
  EXPECT_TRUE(m->validate().ok());
}

TEST(MeshImport, StlAndHierarchy) {
  const auto dir = test::scratchDir();
  test::writeText(dir / "tri.stl",
                  "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\n"
                  "endfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\n"
                  "endfacet\nendsolid t\n");
  auto m = io::readMesh(dir / "tri.stl");
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->triangleCount(), 2u);
  EXPECT_EQ(m->vertexCount(), 4u);  // shared corners joined
  ASSERT_FALSE(m->roots.empty());
  // A PLY *mesh* goes through assimp (readPly is for point clouds); the quad face is triangulated.
  test::writeText(dir / "quad.ply",
                  "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                  "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  auto ply = io::readMesh(dir / "quad.ply");
  ASSERT_TRUE(ply.ok()) << ply.message();
  EXPECT_EQ(ply->triangleCount(), 2u);
  EXPECT_EQ(ply->vertexCount(), 4u);
}

TEST(MeshImport, GltfIsDispatchedToReadGltf) {
  const auto dir = test::scratchDir();
  core::Model model;
  core::Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  mesh.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  mesh.indices = {0, 1, 2};
  mesh.submeshes = {{0, 3, -1}};
  model.addMeshNode(mesh, "tri", glm::mat4(1.0f), R"({"id":7})");
  ASSERT_TRUE(io::writeGltf(model, dir / "t.glb").ok());
  auto viaMesh = io::readMesh(dir / "t.glb");
  ASSERT_TRUE(viaMesh.ok()) << viaMesh.message();
  EXPECT_EQ(viaMesh->nodes[0].extrasJson, R"({"id":7})");  // only readGltf keeps extras
  EXPECT_EQ(viaMesh->meshes[0].positions, mesh.positions);
}

TEST(MeshImport, Errors) {
  const auto dir = test::scratchDir();
  auto missing = io::readMesh(dir / "none.obj");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("io::readMesh(): "), std::string::npos);
  EXPECT_NE(missing.message().find("none.obj: file not found"), std::string::npos) << missing.message();
  test::writeText(dir / "notex.mtl", "newmtl m\nKd 1 1 1\nmap_Kd missing.png\n");
  test::writeText(dir / "notex.obj", "mtllib notex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl m\nf 1 2 3\n");
  auto notex = io::readMesh(dir / "notex.obj");
  ASSERT_FALSE(notex.ok());
  EXPECT_NE(notex.message().find("notex.obj"), std::string::npos);
  EXPECT_NE(notex.message().find("texture 'missing.png' not found"), std::string::npos) << notex.message();
  test::writeBytes(dir / "junk.fbx", {0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
  auto junk = io::readMesh(dir / "junk.fbx");
  ASSERT_FALSE(junk.ok());
  EXPECT_NE(junk.message().find("junk.fbx"), std::string::npos) << junk.message();
}
