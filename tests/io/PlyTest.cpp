#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/Ply.h"

using namespace bsvr;

namespace {

core::PointCloud randomCloud(std::size_t n, bool colors, bool normals, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.0f, 50.0f);
  core::PointCloud c;
  c.reserve(n, colors, normals);
  for (std::size_t i = 0; i < n; ++i) {
    c.positions.emplace_back(u(rng), u(rng), u(rng) * 1e-3f);
    if (colors) c.colors.emplace_back(rng() % 256, rng() % 256, rng() % 256);
    if (normals) c.normals.push_back(glm::normalize(glm::vec3(u(rng), u(rng), u(rng) + 0.5f)));
  }
  return c;
}

void expectError(const core::Result<core::PointCloud>& r, std::initializer_list<std::string> parts) {
  ASSERT_FALSE(r.ok());
  for (const auto& p : parts) EXPECT_NE(r.message().find(p), std::string::npos) << "'" << p << "' not in: " << r.message();
}

}  // namespace

TEST(Ply, RoundTripAllEncodings) {
  const auto dir = test::scratchDir();
  const auto cloud = randomCloud(1000, true, true);
  const std::pair<io::PlyEncoding, const char*> encodings[] = {{io::PlyEncoding::Ascii, "ascii"},
                                                               {io::PlyEncoding::BinaryLittleEndian, "binary_little_endian"},
                                                               {io::PlyEncoding::BinaryBigEndian, "binary_big_endian"}};
  for (const auto& [enc, name] : encodings) {
    SCOPED_TRACE(name);
    const auto path = dir / (std::string(name) + ".ply");
    auto s = io::writePly(cloud, path, enc);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_NE(test::readText(path).find(std::string("format ") + name + " 1.0"), std::string::npos);
    auto back = io::readPly(path);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->positions, cloud.positions);
    EXPECT_EQ(back->colors, cloud.colors);
    EXPECT_EQ(back->normals, cloud.normals);
  }
  // Without colours/normals nothing extra appears.
  const auto plain = randomCloud(10, false, false);
  ASSERT_TRUE(io::writePly(plain, dir / "plain.ply").ok());
  auto back = io::readPly(dir / "plain.ply");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->positions, plain.positions);
  EXPECT_FALSE(back->hasColors());
  EXPECT_FALSE(back->hasNormals());
  EXPECT_EQ(test::listDir(dir).size(), 4u);  // no temporaries left behind
}

TEST(Ply, AsciiWithDoublesFloatColoursExtraPropertiesAndFaces) {
  const auto dir = test::scratchDir();
  test::writeText(dir / "a.ply",
                  "ply\r\nformat ascii 1.0\ncomment from somewhere\nobj_info x\n"
                  "element vertex 3\nproperty double x\nproperty double y\nproperty int flags\nproperty double z\n"
                  "property float red\nproperty float green\nproperty float blue\nproperty float intensity\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                  "1.5 -2 7 3.25 1 0 0.5 0.1\n"
                  "\n"
                  "1e3 0 0 -1 0 1 0 9\n"
                  "+4 5 6 7 0.2 0.4 0.6 1\n"
                  "3 0 1 2\n");
  auto c = io::readPly(dir / "a.ply");
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ(c->positions[0], glm::vec3(1.5f, -2.0f, 3.25f));
  EXPECT_EQ(c->positions[1], glm::vec3(1000.0f, 0.0f, -1.0f));
  EXPECT_EQ(c->positions[2], glm::vec3(4.0f, 5.0f, 7.0f));
  EXPECT_EQ(c->colors[0], glm::u8vec3(255, 0, 128));
  EXPECT_EQ(c->colors[2], glm::u8vec3(51, 102, 153));
  EXPECT_FALSE(c->hasNormals());
}

TEST(Ply, BinaryBigEndianWithMixedTypesAndLeadingElement) {
  const auto dir = test::scratchDir();
  std::string header =
      "ply\nformat binary_big_endian 1.0\nelement camera 1\nproperty float fov\nproperty list uchar uint ids\n"
      "element vertex 2\nproperty ushort id\nproperty double x\nproperty double y\nproperty double z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty float nx\nproperty float ny\n"
      "property float nz\nend_header\n";
  std::vector<std::uint8_t> b(header.begin(), header.end());
  const auto putBE = [&](const void* p, std::size_t n) {
    const auto* q = static_cast<const std::uint8_t*>(p);
    for (std::size_t i = 0; i < n; ++i) b.push_back(q[n - 1 - i]);
  };
  const float fov = 1.0f;
  putBE(&fov, 4);
  b.push_back(2);
  const std::uint32_t ids[2] = {5, 6};
  putBE(&ids[0], 4), putBE(&ids[1], 4);
  for (int v = 0; v < 2; ++v) {
    const std::uint16_t id = 300 + v;
    putBE(&id, 2);
    const double xyz[3] = {0.25 + v, -1.5, 1e-3 * v};
    for (double d : xyz) putBE(&d, 8);
    b.insert(b.end(), {static_cast<std::uint8_t>(10 + v), 20, 30});
    const float n[3] = {0.0f, v ? 1.0f : 0.0f, v ? 0.0f : 1.0f};
    for (float f : n) putBE(&f, 4);
  }
  test::writeBytes(dir / "be.ply", b);
  auto c = io::readPly(dir / "be.ply");
  ASSERT_TRUE(c.ok()) << c.message();
  ASSERT_EQ(c->size(), 2u);
  EXPECT_EQ(c->positions[0], glm::vec3(0.25f, -1.5f, 0.0f));
  EXPECT_EQ(c->positions[1], glm::vec3(1.25f, -1.5f, 1e-3f));
  EXPECT_EQ(c->colors[1], glm::u8vec3(11, 20, 30));
  EXPECT_EQ(c->normals[0], glm::vec3(0, 0, 1));
  EXPECT_EQ(c->normals[1], glm::vec3(0, 1, 0));
}

TEST(Ply, ShortVertexBlock) {
  const auto dir = test::scratchDir();
  ASSERT_TRUE(io::writePly(randomCloud(100, true, false), dir / "cloud.ply").ok());
  auto bytes = test::readBytes(dir / "cloud.ply");
  const std::string text(bytes.begin(), bytes.end());
  const std::size_t headerEnd = text.find("end_header\n") + 11;
  bytes.resize(headerEnd + 41 * 15 + 7);  // 41 whole vertices of 15 bytes and a partial one
  test::writeBytes(dir / "cloud.ply", bytes);
  expectError(io::readPly(dir / "cloud.ply"),
              {"io::readPly(): ", "cloud.ply: vertex block ends after 41 of 100 vertices"});
  // ASCII: fewer lines than declared.
  test::writeText(dir / "short.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nend_header\n1 2 3\n");
  expectError(io::readPly(dir / "short.ply"), {"short.ply", "vertex block ends after 1 of 3 vertices"});
}

TEST(Ply, BadHeadersAndValues) {
  const auto dir = test::scratchDir();
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  test::writeText(dir / "garbage.ply", "hello world\n\x01\x02\x03");
  expectError(io::readPly(dir / "garbage.ply"), {"garbage.ply", "missing 'ply' magic"});
  test::writeText(dir / "format.ply", "ply\nformat binary_middle_endian 1.0\nelement vertex 0\n" + xyz + "end_header\n");
  expectError(io::readPly(dir / "format.ply"), {"format.ply", "unknown format 'binary_middle_endian'"});
  test::writeText(dir / "noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n");
  expectError(io::readPly(dir / "noz.ply"), {"noz.ply", "x, y, z"});
  test::writeText(dir / "list.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + xyz +
                                        "property list uchar float extra\nend_header\n1 2 3 0\n");
  expectError(io::readPly(dir / "list.ply"), {"list.ply", "'extra' is a list"});
  test::writeText(dir / "nan.ply", "ply\nformat ascii 1.0\nelement vertex 2\n" + xyz + "end_header\n1 2 3\n4 five 6\n");
  expectError(io::readPly(dir / "nan.ply"), {"nan.ply", "line 9", "'five'", "'y'"});
  test::writeText(dir / "noend.ply", "ply\nformat ascii 1.0\nelement vertex 2\n" + xyz);
  expectError(io::readPly(dir / "noend.ply"), {"noend.ply", "end_header"});
  test::writeText(dir / "type.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty quad x\nend_header\n");
  expectError(io::readPly(dir / "type.ply"), {"type.ply", "unknown property type 'quad'"});
  test::writeText(dir / "novertex.ply", "ply\nformat ascii 1.0\nelement face 0\nend_header\n");
  expectError(io::readPly(dir / "novertex.ply"), {"novertex.ply", "no 'vertex' element"});
  expectError(io::readPly(dir / "absent.ply"), {"absent.ply", "not found"});
  // Absurd counts are reported, not allocated.
  test::writeText(dir / "huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 999999999999999\n" + xyz +
                                        "end_header\n0123456789ab");
  expectError(io::readPly(dir / "huge.ply"), {"huge.ply", "vertex block ends after 1 of 999999999999999 vertices"});
  test::writeText(dir / "hugea.ply", "ply\nformat ascii 1.0\nelement vertex 999999999999999\n" + xyz +
                                         "end_header\n1 2 3\n");
  expectError(io::readPly(dir / "hugea.ply"), {"hugea.ply", "vertex block ends after 1 of"});
}

TEST(Ply, FailedWriteLeavesNothing) {
  const auto dir = test::scratchDir();
  auto bad = randomCloud(5, true, false);
  bad.colors.pop_back();
  EXPECT_FALSE(io::writePly(bad, dir / "bad.ply").ok());
  EXPECT_FALSE(io::writePly(randomCloud(5, false, false), dir / "missing" / "x.ply").ok());
  EXPECT_TRUE(test::listDir(dir).empty());
}

TEST(Ply, OneMillionPointsBinary) {
  const auto dir = test::scratchDir();
  const auto cloud = randomCloud(1'000'000, true, true, 42);
  ASSERT_TRUE(io::writePly(cloud, dir / "big.ply").ok());
  EXPECT_EQ(std::filesystem::file_size(dir / "big.ply"),
            test::readText(dir / "big.ply").find("end_header\n") + 11 + 1'000'000u * 27u);
  auto back = io::readPly(dir / "big.ply");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), cloud.size());
  EXPECT_TRUE(back->positions == cloud.positions);
  EXPECT_TRUE(back->colors == cloud.colors);
  EXPECT_TRUE(back->normals == cloud.normals);
}
