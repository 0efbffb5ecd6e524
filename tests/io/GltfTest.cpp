#include <glm/gtc/matrix_transform.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>
#include <set>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/Gltf.h"

using namespace bsvr;

namespace {

core::ImageU8 checker(int w, int h, int c, int seed) {
  core::ImageU8 img(w, h, c);
  for (std::size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<std::uint8_t>((i * 53 + seed) % 256);
  return img;
}

// Two meshes, three materials (two on mesh 0), two textures (RGBA and RGB), a 4-node tree with extras.
core::Model makeModel() {
  core::Mesh a;
  a.name = "floor";
  for (int i = 0; i < 6; ++i) {
    a.positions.emplace_back(i * 0.5f, (i % 2) * 1.25f, -0.125f * i);
    a.normals.push_back(glm::normalize(glm::vec3(0.1f * i, 1.0f, 0.2f)));
    a.uvs.emplace_back(i / 5.0f, 1.0f - i / 7.0f);
    a.colors.emplace_back(i * 40, 255 - i * 30, 7, 200 + i);
  }
  a.indices = {0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5};
  a.submeshes = {{0, 6, 0}, {6, 6, 1}};
  a.textures.push_back({"wood", checker(4, 3, 4, 1)});
  core::Material m0;
  m0.name = "woodMat";
  m0.baseColor = {0.9f, 0.8f, 0.7f, 1.0f};
  m0.baseColorTexture = 0;
  m0.metallic = 0.25f;
  m0.roughness = 0.75f;
  m0.doubleSided = true;
  core::Material m1;
  m1.name = "plain";
  m1.baseColor = {0.1f, 0.2f, 0.3f, 0.5f};
  a.materials = {m0, m1};

  core::Mesh b;
  b.name = "roof";
  b.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0.5f}};
  b.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  b.uvs = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  b.indices = {0, 1, 2, 1, 3, 2};
  b.submeshes = {{0, 6, 0}};
  b.textures.push_back({"paint", checker(3, 5, 3, 9)});
  core::Material m2;
  m2.name = "roofMat";
  m2.baseColorTexture = 0;
  b.materials = {m2};

  core::Model model;
  model.meshes = {a, b};
  core::Node root;
  root.name = "building";
  root.local = glm::translate(glm::mat4(1.0f), glm::vec3(10.0f, 0.0f, -3.5f));
  root.children = {1, 2};
  root.extrasJson = R"({"floors":2,"name":"B1"})";
  core::Node floor;
  floor.name = "floor";
  floor.mesh = 0;
  floor.extrasJson = R"({"level":0,"rooms":["a","b"]})";
  core::Node roof;
  roof.name = "roof";
  roof.mesh = 1;
  roof.local = glm::rotate(glm::mat4(1.0f), 0.7f, glm::vec3(0, 1, 0));
  roof.local[3] = glm::vec4(0.0f, 3.0f, 0.0f, 1.0f);
  roof.children = {3};
  core::Node antenna;
  antenna.name = "antenna";
  antenna.local = glm::scale(glm::mat4(1.0f), glm::vec3(1.0f, 2.0f, 1.0f));
  model.nodes = {root, floor, roof, antenna};
  model.roots = {0};
  return model;
}

void expectSameMesh(const core::Mesh& a, const core::Mesh& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.indices, b.indices);
  EXPECT_EQ(a.submeshes, b.submeshes);
  EXPECT_EQ(a.materials, b.materials);
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    EXPECT_EQ(a.textures[i].name, b.textures[i].name);
    EXPECT_EQ(a.textures[i].image, b.textures[i].image) << "texture " << i;
  }
}

void expectSameModel(const core::Model& a, const core::Model& b) {
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t i = 0; i < a.meshes.size(); ++i) expectSameMesh(a.meshes[i], b.meshes[i]);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].name, b.nodes[i].name);
    EXPECT_EQ(a.nodes[i].local, b.nodes[i].local) << "node " << i;
    EXPECT_EQ(a.nodes[i].mesh, b.nodes[i].mesh);
    EXPECT_EQ(a.nodes[i].children, b.nodes[i].children);
    EXPECT_EQ(nlohmann::json::parse(a.nodes[i].extrasJson.empty() ? "null" : a.nodes[i].extrasJson),
              nlohmann::json::parse(b.nodes[i].extrasJson.empty() ? "null" : b.nodes[i].extrasJson));
  }
  EXPECT_EQ(a.roots, b.roots);
}

// Expected counts from the file's own JSON: vertices = POSITION accessor counts (shared accessors
// once), triangles = index counts / 3 over triangle primitives.
struct Counts {
  std::size_t vertices = 0, triangles = 0;
};
Counts countsFromJson(const std::filesystem::path& p) {
  const auto bytes = test::readBytes(p);
  nlohmann::json j;
  if (bytes.size() > 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
    std::uint32_t len;
    std::memcpy(&len, bytes.data() + 12, 4);
    j = nlohmann::json::parse(bytes.begin() + 20, bytes.begin() + 20 + len);
  } else {
    j = nlohmann::json::parse(bytes.begin(), bytes.end());
  }
  Counts c;
  for (const auto& mesh : j["meshes"]) {
    std::set<int> seen;
    for (const auto& prim : mesh["primitives"]) {
      if (prim.value("mode", 4) != 4) continue;
      const int pos = prim["attributes"]["POSITION"];
      if (seen.insert(pos).second) c.vertices += j["accessors"][pos]["count"].get<std::size_t>();
      c.triangles += j["accessors"][prim["indices"].get<int>()]["count"].get<std::size_t>() / 3;
    }
  }
  return c;
}

std::size_t meshVertices(const core::Model& m) {
  std::size_t n = 0;
  for (const auto& mesh : m.meshes) n += mesh.vertexCount();
  return n;
}
std::size_t meshTriangles(const core::Model& m) {
  std::size_t n = 0;
  for (const auto& mesh : m.meshes) n += mesh.triangleCount();
  return n;
}

void expectError(const core::Result<core::Model>& r, std::initializer_list<std::string> parts) {
  ASSERT_FALSE(r.ok());
  for (const auto& p : parts) EXPECT_NE(r.message().find(p), std::string::npos) << "'" << p << "' not in: " << r.message();
}

}  // namespace

TEST(Gltf, GlbRoundTrip) {
  const auto dir = test::scratchDir();
  const auto model = makeModel();
  ASSERT_TRUE(model.validate().ok());
  auto s = io::writeGltf(model, dir / "house.glb");
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(test::listDir(dir), std::vector<std::string>{"house.glb"});
  auto back = io::readGltf(dir / "house.glb");
  ASSERT_TRUE(back.ok()) << back.message();
  expectSameModel(model, *back);
}

TEST(Gltf, GltfRoundTripWritesSideFiles) {
  const auto dir = test::scratchDir();
  const auto model = makeModel();
  auto s = io::writeGltf(model, dir / "house.gltf");
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(test::listDir(dir),
            (std::vector<std::string>{"house.bin", "house.gltf", "paint.png", "wood.png"}));
  const auto j = nlohmann::json::parse(test::readText(dir / "house.gltf"));
  EXPECT_EQ(j["buffers"][0]["uri"], "house.bin");
  EXPECT_EQ(j["nodes"][0]["extras"]["floors"], 2);
  auto back = io::readGltf(dir / "house.gltf");
  ASSERT_TRUE(back.ok()) << back.message();
  expectSameModel(model, *back);
}

TEST(Gltf, UnnamedTexturesGetStemNames) {
  const auto dir = test::scratchDir();
  auto model = makeModel();
  model.meshes[0].textures[0].name.clear();
  ASSERT_TRUE(io::writeGltf(model, dir / "m.gltf").ok());
  EXPECT_TRUE(std::filesystem::exists(dir / "m_tex0.png"));
  auto back = io::readGltf(dir / "m.gltf");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->meshes[0].textures[0].image, model.meshes[0].textures[0].image);
}

TEST(Gltf, FailedWriteLeavesNoFiles) {
  const auto dir = test::scratchDir();
  auto model = makeModel();
  model.nodes[3].extrasJson = "{not json";
  for (const char* name : {"bad.glb", "bad.gltf"}) {
    auto s = io::writeGltf(model, dir / name);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("extrasJson"), std::string::npos) << s.message();
  }
  EXPECT_TRUE(test::listDir(dir).empty());
  EXPECT_FALSE(io::writeGltf(makeModel(), dir / "x.obj").ok());
  EXPECT_FALSE(io::writeGltf(makeModel(), dir / "no-such-dir" / "x.gltf").ok());
  EXPECT_TRUE(test::listDir(dir).empty());
}

TEST(Gltf, RealSampleModelsLoadWithTheirCounts) {
  BSVR_REQUIRE_EXTERNAL("models/Box.gltf");
  struct Case {
    const char* file;
    std::size_t vertices, triangles, textures;
  };
  // Literal counts checked against the files' accessors (countsFromJson below) and the Khronos docs.
  const Case cases[] = {{"Box.gltf", 24, 12, 0},
                        {"Box.glb", 24, 12, 0},
                        {"BoxTextured.gltf", 24, 12, 1},
                        {"Duck.glb", 2399, 4212, 1},
                        {"CesiumMan.glb", 3273, 4672, 1}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.file);
    const auto path = test::externalDataDir() / "models" / c.file;
    if (!std::filesystem::exists(path)) continue;
    const Counts expected = countsFromJson(path);
    EXPECT_EQ(expected.vertices, c.vertices);
    EXPECT_EQ(expected.triangles, c.triangles);
    auto m = io::readGltf(path);
    ASSERT_TRUE(m.ok()) << m.message();
    EXPECT_EQ(meshVertices(*m), expected.vertices);
    EXPECT_EQ(meshTriangles(*m), expected.triangles);
    EXPECT_TRUE(m->validate().ok());
    std::size_t textures = 0;
    for (const auto& mesh : m->meshes) {
      textures += mesh.textures.size();
      EXPECT_EQ(mesh.normals.size(), mesh.positions.size());
      for (const auto& t : mesh.textures) {
        EXPECT_GT(t.image.width, 0);
        EXPECT_TRUE(t.image.channels == 3 || t.image.channels == 4);
      }
    }
    EXPECT_EQ(textures, c.textures);
    EXPECT_FALSE(m->roots.empty());
    EXPECT_GT(m->triangleCount(), 0u);  // instanced through the node tree
  }
}

TEST(Gltf, DuckDetails) {
  BSVR_REQUIRE_EXTERNAL("models/Duck.glb");
  auto m = io::readGltf(test::externalDataDir() / "models/Duck.glb");
  ASSERT_TRUE(m.ok()) << m.message();
  ASSERT_EQ(m->meshes.size(), 1u);
  const auto& mesh = m->meshes[0];
  EXPECT_EQ(mesh.uvs.size(), 2399u);
  ASSERT_EQ(mesh.materials.size(), 1u);
  EXPECT_EQ(mesh.materials[0].baseColorTexture, 0);
  ASSERT_EQ(mesh.textures.size(), 1u);
  EXPECT_EQ(mesh.textures[0].image.width, 512);
  EXPECT_EQ(mesh.textures[0].image.height, 512);
  // The duck's nodes: a root (matrix scale 0.01) over a camera node and the mesh node.
  ASSERT_EQ(m->nodes.size(), 3u);
  EXPECT_EQ(m->roots, std::vector<int>{0});
  EXPECT_EQ(m->nodes[0].children, (std::vector<int>{2, 1}));
  EXPECT_EQ(m->nodes[2].mesh, 0);
  EXPECT_EQ(m->nodes[1].mesh, -1);
  EXPECT_NEAR(m->nodes[0].local[0][0], 0.01f, 1e-7f);
  EXPECT_NEAR(m->nodes[1].local[3][0], 400.113f, 1e-3f);
  glm::vec3 lo, hi;
  const auto flat = m->flatten();
  ASSERT_TRUE(flat.bounds(lo, hi));
  // About 1.6 units tall once the root's scale is applied: along +z, since glTF's +y becomes bsvr's +z.
  EXPECT_GT(hi.z - lo.z, 0.5f);
  EXPECT_GT(hi.z - lo.z, hi.y - lo.y);
}

TEST(Gltf, YUpFilesComeInZUpAndWritesGoOutYUp) {
  // A vertex one metre above the floor in bsvr (z = 1) must be at glTF y = 1 in the file.
  core::Model model;
  core::Mesh tri;
  tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
  tri.indices = {0, 1, 2};
  model.addMeshNode(tri, "tri");
  const auto path = test::scratchDir() / "axes.gltf";
  ASSERT_TRUE(io::writeGltf(model, path));
  std::ifstream in(path);
  const auto doc = nlohmann::json::parse(in);
  const auto& mat = doc.at("nodes").at(0).at("matrix");
  glm::mat4 m;
  for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = mat.at(i).get<float>();
  const glm::vec4 top = m * glm::vec4(0, 0, 1, 1);
  EXPECT_EQ(top, glm::vec4(0, 1, 0, 1));
  // Reading it back restores the identity exactly.
  auto back = io::readGltf(path);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->nodes[0].local, glm::mat4(1.0f));
}

TEST(Gltf, KhronosBoxRootUndoesItsOwnZUpToYUpMatrix) {
  // Box.gltf was exported from a z-up tool: its root holds the z-up -> y-up rotation, so in bsvr's
  // z-up world the box's mesh node ends up with exactly the identity transform.
  BSVR_REQUIRE_EXTERNAL("models/Box.gltf");
  auto m = io::readGltf(test::externalDataDir() / "models/Box.gltf");
  ASSERT_TRUE(m) << m.message();
  const auto world = m->worldTransforms();
  for (std::size_t n = 0; n < m->nodes.size(); ++n)
    if (m->nodes[n].mesh >= 0) EXPECT_EQ(world[n], glm::mat4(1.0f)) << "node " << n;
}

TEST(Gltf, TruncatedAndWrongMagicGlb) {
  const auto dir = test::scratchDir();
  ASSERT_TRUE(io::writeGltf(makeModel(), dir / "ok.glb").ok());
  auto bytes = test::readBytes(dir / "ok.glb");
  auto shortBytes = bytes;
  shortBytes.resize(bytes.size() / 2);
  test::writeBytes(dir / "chair.glb", shortBytes);
  expectError(io::readGltf(dir / "chair.glb"), {"io::readGltf()", "chair.glb", "truncated"});
  shortBytes.resize(7);
  test::writeBytes(dir / "tiny.glb", shortBytes);
  expectError(io::readGltf(dir / "tiny.glb"), {"tiny.glb", "truncated"});
  auto magic = bytes;
  std::memcpy(magic.data(), "gLtf", 4);
  test::writeBytes(dir / "magic.glb", magic);
  expectError(io::readGltf(dir / "magic.glb"), {"magic.glb", "magic 'gLtf'"});
  // BIN chunk length pointing past the end of the file, with a consistent total length.
  auto bin = bytes;
  std::uint32_t jsonLen;
  std::memcpy(&jsonLen, bin.data() + 12, 4);
  const std::uint32_t huge = 0x7fffffff;
  std::memcpy(bin.data() + 20 + jsonLen, &huge, 4);
  test::writeBytes(dir / "bin.glb", bin);
  expectError(io::readGltf(dir / "bin.glb"), {"bin.glb", "BIN chunk"});
}

TEST(Gltf, MissingExternalTextureAndBuffer) {
  const auto dir = test::scratchDir();
  ASSERT_TRUE(io::writeGltf(makeModel(), dir / "chair.gltf").ok());
  std::filesystem::remove(dir / "wood.png");
  expectError(io::readGltf(dir / "chair.gltf"), {"io::readGltf()", "chair.gltf", "texture image 0 'wood.png' not found"});
  test::writeText(dir / "wood.png", "garbage, not a png");
  expectError(io::readGltf(dir / "chair.gltf"), {"chair.gltf", "texture image 0 'wood.png'", "decoded"});
  std::filesystem::remove(dir / "chair.bin");
  expectError(io::readGltf(dir / "chair.gltf"), {"chair.gltf", "buffer file 'chair.bin' not found"});
  expectError(io::readGltf(dir / "absent.gltf"), {"absent.gltf", "not found"});
}

TEST(Gltf, AccessorAndIndexOutOfRange) {
  const auto dir = test::scratchDir();
  ASSERT_TRUE(io::writeGltf(makeModel(), dir / "m.gltf").ok());
  const auto original = nlohmann::json::parse(test::readText(dir / "m.gltf"));
  {
    auto j = original;
    j["accessors"][0]["count"] = 1000000;
    test::writeText(dir / "big.gltf", j.dump());
    expectError(io::readGltf(dir / "big.gltf"), {"big.gltf", "accessor 0", "out of range"});
    j["accessors"][0]["count"] = std::uint64_t(1) << 62;
    test::writeText(dir / "big.gltf", j.dump());
    expectError(io::readGltf(dir / "big.gltf"), {"big.gltf", "accessor 0", "out of range"});
  }
  {
    auto j = original;
    j["meshes"][0]["primitives"][0]["indices"] = 99;
    test::writeText(dir / "idx.gltf", j.dump());
    expectError(io::readGltf(dir / "idx.gltf"), {"idx.gltf", "indices accessor"});
  }
  {
    auto j = original;
    j["bufferViews"][0]["byteLength"] = 1 << 30;
    test::writeText(dir / "view.gltf", j.dump());
    expectError(io::readGltf(dir / "view.gltf"), {"view.gltf", "bufferView 0"});
  }
  {
    test::writeText(dir / "syntax.gltf", "{ \"asset\": ");
    auto r = io::readGltf(dir / "syntax.gltf");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("syntax.gltf"), std::string::npos) << r.message();
  }
}

TEST(Gltf, StripsFansAndNonIndexedPrimitives) {
  const auto dir = test::scratchDir();
  // A hand-written file: one strip of 4 vertices (2 triangles), one non-indexed fan of 5 (3
  // triangles) and a LINES primitive that is skipped.
  std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, /*fan*/ 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, -1, 0, 1};
  std::vector<std::uint16_t> strip = {0, 1, 2, 3};
  std::vector<std::uint8_t> buf(pos.size() * 4 + strip.size() * 2);
  std::memcpy(buf.data(), pos.data(), pos.size() * 4);
  std::memcpy(buf.data() + pos.size() * 4, strip.data(), strip.size() * 2);
  test::writeBytes(dir / "p.bin", buf);
  nlohmann::json j = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"uri", "p.bin"}, {"byteLength", buf.size()}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                       {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 60}},
                       {{"buffer", 0}, {"byteOffset", 108}, {"byteLength", 8}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                     {{"bufferView", 1}, {"componentType", 5126}, {"count", 5}, {"type", "VEC3"}},
                     {{"bufferView", 2}, {"componentType", 5123}, {"count", 4}, {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"mode", 5}},
                                   {{"attributes", {{"POSITION", 1}}}, {"mode", 6}},
                                   {{"attributes", {{"POSITION", 0}}}, {"mode", 1}}}}}}},
      {"nodes", {{{"mesh", 0}, {"name", "n"}, {"translation", {1, 2, 3}}}}},
      {"scenes", {{{"nodes", {0}}}}}};
  test::writeText(dir / "p.gltf", j.dump());
  auto m = io::readGltf(dir / "p.gltf");
  ASSERT_TRUE(m.ok()) << m.message();
  ASSERT_EQ(m->meshes.size(), 1u);
  const auto& mesh = m->meshes[0];
  EXPECT_EQ(mesh.vertexCount(), 9u);
  EXPECT_EQ(mesh.triangleCount(), 5u);
  EXPECT_EQ(mesh.submeshes.size(), 2u);
  // Strip: (0,1,2), (2,1,3); fan around vertex 4 (base 4): (4,5,6), (4,6,7), (4,7,8).
  EXPECT_EQ(mesh.indices, (std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3, 4, 5, 6, 4, 6, 7, 4, 7, 8}));
  // No NORMAL in the file: smooth normals were computed, +z for the flat strip.
  ASSERT_EQ(mesh.normals.size(), 9u);
  EXPECT_NEAR(mesh.normals[0].z, 1.0f, 1e-5f);
  // The root's glTF translation (1, 2, 3) is (1, -3, 2) in bsvr's z-up frame.
  EXPECT_EQ(m->nodes[0].local[3], glm::vec4(1, -3, 2, 1));
}
