#include <gtest/gtest.h>

#include <cmath>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/MapServer.h"

using namespace bsvr;

namespace {

void expectError(const core::Result<core::OccupancyGrid>& r, std::initializer_list<std::string> parts) {
  ASSERT_FALSE(r.ok());
  for (const auto& p : parts) EXPECT_NE(r.message().find(p), std::string::npos) << "'" << p << "' not in: " << r.message();
}

void roundTrip(double occupiedThresh, double freeThresh, int unknownByte) {
  const auto dir = test::scratchDir();
  core::OccupancyGrid grid(7, 5, 0.1, core::Pose::fromXYYaw(1.5, -2.25, 0.3));
  grid.occupiedThresh = occupiedThresh;
  grid.freeThresh = freeThresh;
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) {
      const int k = (x * 3 + y * 5) % 3;
      grid.setProbability(x, y, k == 0 ? 0.95 : k == 1 ? 0.05 : 0.5);
    }
  auto s = io::writeMapYaml(grid, dir / "floor2.yaml");
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(test::listDir(dir), (std::vector<std::string>{"floor2.pgm", "floor2.yaml"}));
  auto back = io::readMapYaml(dir / "floor2.yaml");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->width(), 7);
  ASSERT_EQ(back->height(), 5);
  EXPECT_DOUBLE_EQ(back->resolution(), 0.1);
  EXPECT_NEAR(back->origin().translation().x, 1.5, 1e-12);
  EXPECT_NEAR(back->origin().translation().y, -2.25, 1e-12);
  EXPECT_NEAR(back->origin().yaw(), 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(back->occupiedThresh, occupiedThresh);
  EXPECT_DOUBLE_EQ(back->freeThresh, freeThresh);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) EXPECT_EQ(back->state(x, y), grid.state(x, y)) << x << "," << y;
  // Grid row 0 is the bottom: it is the last image row in the PGM.
  const auto pgm = test::readBytes(dir / "floor2.pgm");
  const std::size_t data = pgm.size() - 35;
  const auto expectByte = [&](int x, int y) {
    const auto st = grid.state(x, y);
    return st == core::CellState::Occupied ? 0 : st == core::CellState::Free ? 254 : unknownByte;
  };
  for (int x = 0; x < 7; ++x) {
    EXPECT_EQ(pgm[data + 4 * 7 + x], expectByte(x, 0));
    EXPECT_EQ(pgm[data + x], expectByte(x, 4));
  }
  const auto meta = io::readMapMetadata(dir / "floor2.yaml");
  ASSERT_TRUE(meta.ok()) << meta.message();
  EXPECT_EQ(meta->mode, io::MapMode::Trinary);
  EXPECT_FALSE(meta->negate);
}

}  // namespace

TEST(MapServer, YamlPgmRoundTrip) {
  SCOPED_TRACE("map_server defaults");
  roundTrip(0.65, 0.196, 205);
}

TEST(MapServer, YamlPgmRoundTripOtherThresholds) {
  // 205 would read back as free with free_thresh 0.2: the writer picks the middle of the band.
  roundTrip(0.7, 0.2, 140);
}

TEST(MapServer, AsciiPgmScaleModeAndNegate) {
  const auto dir = test::scratchDir();
  // 3x2, maxval 100 with comments between the header fields.
  test::writeText(dir / "m.pgm", "P2\n# comment\n3 # inline\n2\n100\n0 50 100\n  80 20\n10\n");
  test::writeText(dir / "m.yaml", "image: m.pgm\nresolution: 0.25\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\n"
                                  "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n");
  auto g = io::readMapYaml(dir / "m.yaml");
  ASSERT_TRUE(g.ok()) << g.message();
  ASSERT_EQ(g->width(), 3);
  ASSERT_EQ(g->height(), 2);
  // Top image row (0 50 100) is grid row 1. Value v scaled to 255; p = (255 - v') / 255.
  EXPECT_EQ(g->state(0, 1), core::CellState::Occupied);     // v = 0 -> p = 1
  EXPECT_NEAR(g->probability(1, 1), (255 - std::lround(127.5)) / 255.0, 1e-4);
  EXPECT_EQ(g->state(2, 1), core::CellState::Free);          // v = 100 -> 255 -> p = 0
  EXPECT_NEAR(g->probability(0, 0), (255 - 204) / 255.0, 1e-4);  // 80 -> 204
  EXPECT_EQ(g->state(1, 0), core::CellState::Occupied);      // 20 -> 51 -> p = 0.8
  EXPECT_NEAR(g->cellCentre(0, 0).x, -1.0 + 0.125, 1e-9);
  // negate flips the meaning of pixel values.
  test::writeText(dir / "n.yaml", "image: m.pgm\nresolution: 0.25\norigin: [0, 0, 0]\nnegate: 1\n"
                                  "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  auto n = io::readMapYaml(dir / "n.yaml");
  ASSERT_TRUE(n.ok()) << n.message();
  EXPECT_EQ(n->state(0, 1), core::CellState::Free);
  EXPECT_EQ(n->state(2, 1), core::CellState::Occupied);
  EXPECT_EQ(n->state(1, 1), core::CellState::Unknown);  // trinary default: p = 0.5 between thresholds
}

TEST(MapServer, WillowGarageMap) {
  BSVR_REQUIRE_EXTERNAL("maps/willow-full-0.05.pgm");
  const auto path = test::externalDataDir() / "maps/willow-full-0.05.pgm";
  // Independent count of the raw bytes: the raster is the last width*height bytes. The file is not
  // purely trinary (GIMP left every grey level in it), so each byte is classified with map_server's
  // rule p = (255 - v) / 255: occupied if p > 0.65, free if p < 0.196, unknown otherwise.
  const auto bytes = test::readBytes(path);
  const int w = 1165, h = 945;
  ASSERT_GE(bytes.size(), static_cast<std::size_t>(w) * h);
  const std::size_t start = bytes.size() - static_cast<std::size_t>(w) * h;
  const auto classify = [](std::uint8_t v) {
    const double p = (255 - v) / 255.0;
    return p > 0.65 ? core::CellState::Occupied : p < 0.196 ? core::CellState::Free : core::CellState::Unknown;
  };
  std::size_t free = 0, occ = 0, unk = 0, exact254 = 0, exact0 = 0, exact205 = 0;
  for (std::size_t i = start; i < bytes.size(); ++i) {
    const auto st = classify(bytes[i]);
    free += st == core::CellState::Free;
    occ += st == core::CellState::Occupied;
    unk += st == core::CellState::Unknown;
    exact254 += bytes[i] == 254;
    exact0 += bytes[i] == 0;
    exact205 += bytes[i] == 205;
  }
  io::MapMetadata meta;
  meta.resolution = 0.05;
  auto g = io::readPgmGrid(path, meta);
  ASSERT_TRUE(g.ok()) << g.message();
  EXPECT_EQ(g->width(), w);
  EXPECT_EQ(g->height(), h);
  EXPECT_DOUBLE_EQ(g->resolution(), 0.05);
  const auto counts = g->counts();
  EXPECT_EQ(counts.free, free);
  EXPECT_EQ(counts.occupied, occ);
  EXPECT_EQ(counts.unknown, unk);
  // The three canonical values dominate and land in their classes.
  EXPECT_GE(counts.free, exact254);
  EXPECT_GE(counts.occupied, exact0);
  EXPECT_GE(counts.unknown, exact205);
  EXPECT_GT(exact205 + exact254, bytes.size() * 8 / 10);
  EXPECT_GT(free, 100000u);
  EXPECT_GT(occ, 10000u);
  // Orientation: grid (x, y) is image row h-1-y.
  for (int y = 0; y < h; y += 37)
    for (int x = 0; x < w; x += 41) {
      const std::uint8_t v = bytes[start + static_cast<std::size_t>(h - 1 - y) * w + x];
      ASSERT_EQ(g->state(x, y), classify(v)) << x << "," << y;
    }
}

TEST(MapServer, BadInputs) {
  const auto dir = test::scratchDir();
  std::string p5 = "P5\n10 10\n255\n";
  p5 += std::string(50, '\xfe');
  test::writeText(dir / "short.pgm", p5);
  io::MapMetadata meta;
  expectError(io::readPgmGrid(dir / "short.pgm", meta),
              {"io::readPgmGrid()", "short.pgm", "50 bytes", "10x10 = 100"});
  test::writeText(dir / "long.pgm", "P2\n2 2\n255\n1 2 3 4 5\n");
  expectError(io::readPgmGrid(dir / "long.pgm", meta), {"long.pgm", "more pixel values"});
  test::writeText(dir / "huge.pgm", "P2\n99999 99999\n255\n1 2 3\n");
  expectError(io::readPgmGrid(dir / "huge.pgm", meta), {"huge.pgm", "3 values", "99999x99999"});
  test::writeText(dir / "deep.pgm", "P5\n2 2\n65535\n12345678");
  expectError(io::readPgmGrid(dir / "deep.pgm", meta), {"deep.pgm", "maxval 65535"});
  test::writeText(dir / "colour.pgm", "P6\n2 2\n255\n");
  expectError(io::readPgmGrid(dir / "colour.pgm", meta), {"colour.pgm", "not a PGM"});

  test::writeText(dir / "map.yaml", "image: short.pgm\norigin: [0, 0, 0]\nnegate: 0\n");
  expectError(io::readMapYaml(dir / "map.yaml"), {"io::readMapYaml(): ", "map.yaml: field 'resolution' missing"});
  test::writeText(dir / "syntax.yaml", "image: [unclosed\nresolution: 0.05\n");
  expectError(io::readMapYaml(dir / "syntax.yaml"), {"syntax.yaml", "YAML syntax error"});
  test::writeText(dir / "noimg.yaml", "image: absent.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n");
  expectError(io::readMapYaml(dir / "noimg.yaml"), {"noimg.yaml", "absent.pgm", "not found"});
  test::writeText(dir / "res.yaml", "image: short.pgm\nresolution: fine\norigin: [0, 0, 0]\n");
  expectError(io::readMapYaml(dir / "res.yaml"), {"res.yaml", "'resolution'", "invalid"});
  test::writeText(dir / "mode.yaml", "image: short.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n");
  expectError(io::readMapYaml(dir / "mode.yaml"), {"mode.yaml", "'mode'", "fancy"});
}
