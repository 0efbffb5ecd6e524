// mapping/eval: map evaluation on a box room whose answers are known — Gaussian noise off the faces
// (the RMS is sigma), exact distances to faces, edges and corners, coverage with one wall missing, the
// free-space test that drops the outer faces, the laser-height check, the file round trip and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

#include "TestSupport.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/eval/MapEval.h"

namespace fs = std::filesystem;
using bsvr::core::CellState;
using bsvr::core::Mesh;
using bsvr::core::OccupancyGrid;
using bsvr::core::PointCloud;
using namespace bsvr::mapping;

namespace {

constexpr float L = 4.0f, W = 3.0f, H = 2.5f;  // room [0,L] x [0,W] x [0,H]

struct Face {
  glm::vec3 o, u, v;  // corner and the two edges; normal = normalize(cross(u, v))
  glm::vec3 normal() const { return glm::normalize(glm::cross(u, v)); }
};

// Inward-facing room faces: 0 floor, 1 ceiling, 2 wall x=0, 3 wall x=L, 4 wall y=0, 5 wall y=W.
std::vector<Face> roomFaces() {
  return {{{0, 0, 0}, {L, 0, 0}, {0, W, 0}},    {{0, 0, H}, {0, W, 0}, {L, 0, 0}},
          {{0, 0, 0}, {0, W, 0}, {0, 0, H}},    {{L, 0, 0}, {0, 0, H}, {0, W, 0}},
          {{0, 0, 0}, {0, 0, H}, {L, 0, 0}},    {{0, W, 0}, {L, 0, 0}, {0, 0, H}}};
}

// The walls' outer faces, `t` outside the room (a wall slab t thick), facing out.
std::vector<Face> outerWalls(float t) {
  const float x0 = -t, x1 = L + t, y0 = -t, y1 = W + t, w = x1 - x0, d = y1 - y0;
  return {{{x0, y0, 0}, {0, 0, H}, {0, d, 0}}, {{x1, y0, 0}, {0, d, 0}, {0, 0, H}},
          {{x0, y0, 0}, {w, 0, 0}, {0, 0, H}}, {{x0, y1, 0}, {0, 0, H}, {w, 0, 0}}};
}

Mesh meshOf(const std::vector<Face>& faces) {
  Mesh m;
  for (const Face& f : faces) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    m.positions.insert(m.positions.end(), {f.o, f.o + f.u, f.o + f.u + f.v, f.o + f.v});
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  m.computeNormals();
  return m;
}

// `perFace` points uniformly on each face, `margin` away from its edges, moved along the normal by
// N(0, sigma) (sigma 0: on the face).
PointCloud sampleFaces(const std::vector<Face>& faces, std::size_t perFace, float margin, double sigma,
                       std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma > 0 ? sigma : 1.0);
  PointCloud c;
  for (const Face& f : faces) {
    const float lu = glm::length(f.u), lv = glm::length(f.v);
    std::uniform_real_distribution<float> su(margin / lu, 1 - margin / lu), sv(margin / lv, 1 - margin / lv);
    for (std::size_t k = 0; k < perFace; ++k) {
      const double off = sigma > 0 ? noise(rng) : 0.0;
      c.positions.push_back(f.o + su(rng) * f.u + sv(rng) * f.v + static_cast<float>(off) * f.normal());
    }
  }
  return c;
}

// A regular lattice on each face (spacing `step`), as a dense fused map would hold it.
PointCloud latticeFaces(const std::vector<Face>& faces, float step) {
  PointCloud c;
  for (const Face& f : faces) {
    const int nu = static_cast<int>(std::round(glm::length(f.u) / step)), nv = static_cast<int>(std::round(glm::length(f.v) / step));
    for (int i = 0; i <= nu; ++i)
      for (int j = 0; j <= nv; ++j)
        c.positions.push_back(f.o + (static_cast<float>(i) / nu) * f.u + (static_cast<float>(j) / nv) * f.v);
  }
  return c;
}

// 5 cm grid over [-0.5, L+0.5] x [-0.5, W+0.5]: the room Free, the wall slab (0.2 m) Occupied, the
// outside Unknown — what `bsvr building generate` writes.
OccupancyGrid roomGrid(double slabThickness = 0.2) {
  const double res = 0.05;
  OccupancyGrid g(static_cast<int>((L + 1) / res + 0.5), static_cast<int>((W + 1) / res + 0.5), res,
                  bsvr::core::Pose({1, 0, 0, 0}, {-0.5, -0.5, 0}));
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x) {
      const glm::dvec2 c = g.cellCentre(x, y);
      const bool inside = c.x > 0 && c.x < L && c.y > 0 && c.y < W;
      const double t = slabThickness;
      const bool slab = c.x > -t && c.x < L + t && c.y > -t && c.y < W + t;
      g.setProbability(x, y, inside ? 0.05 : slab ? 0.95 : 0.5);
    }
  return g;
}

}  // namespace

TEST(MapEval, DistanceStatsConventions) {
  const DistanceStats s = computeDistanceStats({0.005, 0.015, 0.03, 0.01, 0.5}, 0.2);
  EXPECT_EQ(s.count, 5u);
  EXPECT_EQ(s.inliers, 4u);
  EXPECT_EQ(s.outliers, 1u);
  EXPECT_DOUBLE_EQ(s.outlierShare, 0.2);
  EXPECT_NEAR(s.rms, std::sqrt((0.005 * 0.005 + 0.015 * 0.015 + 0.03 * 0.03 + 0.01 * 0.01) / 4), 1e-15);
  EXPECT_NEAR(s.mean, 0.015, 1e-15);
  EXPECT_NEAR(s.median, 0.0125, 1e-15);           // mean of the middle two of 4 inliers
  EXPECT_NEAR(s.p95, 0.015 + 0.85 * 0.015, 1e-15);  // position 0.95 * 3 = 2.85 between 0.015 and 0.03
  EXPECT_DOUBLE_EQ(s.max, 0.03);
  EXPECT_DOUBLE_EQ(s.maxAll, 0.5);
  EXPECT_DOUBLE_EQ(s.within1cm, 0.4);  // 0.005 and 0.01 (inclusive)
  EXPECT_DOUBLE_EQ(s.within2cm, 0.6);
  EXPECT_DOUBLE_EQ(s.within5cm, 0.8);
}

TEST(MapEval, ExactDistancesToFacesEdgesAndCorners) {
  const Mesh room = meshOf(roomFaces());
  const std::vector<glm::vec3> pts = {
      {0.3f, 1.5f, 1.0f},         // inside, 0.3 from wall x=0 (nearest)
      {-0.2f, 1.5f, 1.0f},        // outside the wall x=0
      {2.0f, 1.5f, 0.07f},        // 0.07 above the floor
      {-0.3f, -0.4f, 1.0f},       // outside, nearest the vertical edge x=y=0: 0.5
      {-0.3f, -0.4f, H + 1.2f},   // outside, nearest the top corner: sqrt(0.09+0.16+1.44) = 1.3
      {2.0f, 1.5f, 1.25f},        // the centre: 1.25 to floor and ceiling
      {L, 1.0f, 2.0f},            // on a face
  };
  auto d = pointToMeshDistances(pts, room);
  ASSERT_TRUE(d) << d.message();
  const std::vector<double> want = {0.3, 0.2, 0.07, 0.5, 1.3, 1.25, 0.0};
  ASSERT_EQ(d->size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_NEAR((*d)[i], want[i], 2e-6) << "point " << i;
}

TEST(MapEval, GaussianNoiseGivesSigmaAsRms) {
  const double sigma = 0.01;
  const std::size_t perFace = 4000, n = 6 * perFace;
  // 0.1 m from the edges, so that (|noise| < 10 sigma) the point's own face is the nearest.
  PointCloud cloud = sampleFaces(roomFaces(), perFace, 0.1f, sigma, 7);
  // Outliers: 60 points around the centre, 1.25 m from floor and ceiling.
  for (int k = 0; k < 60; ++k) cloud.positions.push_back({1.8f + 0.005f * k, 1.5f, 1.25f});
  auto r = evaluateMap(cloud, meshOf(roomFaces()), nullptr, nullptr);
  ASSERT_TRUE(r) << r.message();
  const DistanceStats& s = r->distance;
  EXPECT_EQ(s.count, n + 60);
  EXPECT_EQ(s.outliers, 60u);
  EXPECT_EQ(s.inliers, n);
  // The distance is |N(0, sigma)|: E[d^2] = sigma^2 with relative std sqrt(2/n) of the mean square,
  // so the RMS has relative std sqrt(1/(2n)) = 0.46 %; 4 of them as tolerance.
  EXPECT_NEAR(s.rms, sigma, 4 * sigma * std::sqrt(1.0 / (2.0 * n)));
  // E|d| = sigma sqrt(2/pi), std of the mean sigma sqrt((1 - 2/pi)/n).
  EXPECT_NEAR(s.mean, sigma * std::sqrt(2 / std::numbers::pi), 4 * sigma * std::sqrt((1 - 2 / std::numbers::pi) / n));
  EXPECT_NEAR(s.median, 0.6745 * sigma, 0.03 * sigma);
  EXPECT_NEAR(s.p95, 1.96 * sigma, 0.06 * sigma);
  // P(|d| <= sigma) = 0.6827, P(<= 2 sigma) = 0.9545, binomial std <= 0.5/sqrt(n); shares over all points.
  const double tol = 4 * 0.5 / std::sqrt(static_cast<double>(n));
  const double f = static_cast<double>(n) / static_cast<double>(n + 60);
  EXPECT_NEAR(s.within1cm, 0.6827 * f, tol);
  EXPECT_NEAR(s.within2cm, 0.9545 * f, tol);
  EXPECT_NEAR(s.maxAll, 1.25, 1e-6);
  // Over all points the outliers count in full.
  EXPECT_NEAR(s.rmsAll, std::sqrt((n * s.rms * s.rms + 60 * 1.25 * 1.25) / (n + 60)), 1e-6);
}

TEST(MapEval, CoverageLosesTheMissingWallsShare) {
  const std::vector<Face> faces = roomFaces();
  const Mesh room = meshOf(faces);
  const PointCloud full = latticeFaces(faces, 0.01f);
  auto all = evaluateCoverage(room, full, SurfaceKind::Wall, nullptr);
  ASSERT_TRUE(all) << all.message();
  const double bandArea = 2 * (L + W) * 2.3;  // walls clipped to 0.1..2.4 m
  EXPECT_NEAR(all->area, bandArea, 1e-4);
  // About one sample per 2 cm x 2 cm.
  EXPECT_NEAR(static_cast<double>(all->samples), bandArea / 4e-4, 0.02 * bandArea / 4e-4);
  EXPECT_GT(all->share, 0.999);
  auto floor = evaluateCoverage(room, full, SurfaceKind::Floor, nullptr);
  ASSERT_TRUE(floor) << floor.message();
  EXPECT_NEAR(floor->area, L * W, 1e-4);  // the ceiling is neither wall nor floor
  EXPECT_GT(floor->share, 0.999);

  // Without the wall x = 0 (3 m of 14 m of wall): its share is gone, except the strips within the
  // coverage radius of the two neighbouring walls (2 x 3 cm of its 3 m).
  std::vector<Face> partial = faces;
  partial.erase(partial.begin() + 2);
  auto missing = evaluateCoverage(room, latticeFaces(partial, 0.01f), SurfaceKind::Wall, nullptr);
  ASSERT_TRUE(missing) << missing.message();
  EXPECT_EQ(missing->samples, all->samples);  // same seed, same samples
  const double expected = (2 * (L + W) - W + 2 * 0.03) / (2 * (L + W));
  EXPECT_NEAR(missing->share, expected, 0.004);
  EXPECT_LT(missing->share, 1 - W / (2 * (L + W)) + 0.006);

  // Per height band: a map that stops at 1.5 m (a camera low down that never looks up) covers the
  // bands below in full, the band 1.1-1.6 m for its lower 0.4 m (plus the coverage radius), and
  // nothing above; the bands' samples add up to the total.
  PointCloud low;
  for (const glm::vec3& p : full.positions)
    if (p.z <= 1.5f) low.positions.push_back(p);
  auto banded = evaluateCoverage(room, low, SurfaceKind::Wall, nullptr);
  ASSERT_TRUE(banded) << banded.message();
  ASSERT_EQ(banded->bands.size(), 5u);  // 0.1-0.6-1.1-1.6-2.1-2.4 m
  EXPECT_DOUBLE_EQ(banded->bands.back().zMin, 2.1);
  EXPECT_DOUBLE_EQ(banded->bands.back().zMax, 2.4);
  std::size_t sum = 0;
  for (const auto& b : banded->bands) sum += b.samples;
  EXPECT_EQ(sum, banded->samples);
  EXPECT_GT(banded->bands[0].share, 0.999);
  EXPECT_GT(banded->bands[1].share, 0.999);
  EXPECT_NEAR(banded->bands[2].share, (0.4 + 0.03) / 0.5, 0.02);
  EXPECT_EQ(banded->bands[3].covered, 0u);
  EXPECT_EQ(banded->bands[4].covered, 0u);
  auto floorBands = evaluateCoverage(room, full, SurfaceKind::Floor, nullptr);
  EXPECT_TRUE(floorBands->bands.empty());  // bands are for walls
  // Where the map is missing: exactly the uncovered samples, all above the map's top.
  MapEvalOptions keep;
  keep.keepUncovered = true;
  auto where = evaluateCoverage(room, low, SurfaceKind::Wall, nullptr, keep);
  ASSERT_TRUE(where) << where.message();
  EXPECT_TRUE(banded->uncovered.empty());  // only when asked for
  ASSERT_EQ(where->uncovered.size(), where->samples - where->covered);
  for (const glm::vec3& p : where->uncovered) ASSERT_GT(p.z, 1.5f + 0.029f);
}

TEST(MapEval, FreeSpaceTestDropsTheOuterFaces) {
  std::vector<Face> faces = roomFaces();
  const std::vector<Face> outer = outerWalls(0.2f);
  faces.insert(faces.end(), outer.begin(), outer.end());
  const Mesh building = meshOf(faces);
  const PointCloud inside = latticeFaces(roomFaces(), 0.01f);  // only what a camera inside sees
  const OccupancyGrid grid = roomGrid();

  auto noGrid = evaluateCoverage(building, inside, SurfaceKind::Wall, nullptr);
  ASSERT_TRUE(noGrid) << noGrid.message();
  const double innerLen = 2 * (L + W), outerLen = 2 * (L + W + 0.8);
  EXPECT_NEAR(noGrid->share, innerLen / (innerLen + outerLen), 0.01);
  EXPECT_EQ(noGrid->hidden, 0u);

  auto withGrid = evaluateCoverage(building, inside, SurfaceKind::Wall, &grid);
  ASSERT_TRUE(withGrid) << withGrid.message();
  EXPECT_GT(withGrid->share, 0.999);
  EXPECT_EQ(withGrid->samples + withGrid->hidden, noGrid->samples);
  EXPECT_NEAR(static_cast<double>(withGrid->hidden) / noGrid->samples, outerLen / (innerLen + outerLen), 0.01);

  // Walls exactly as thick as the probe (0.1 m) with their inner faces on cell boundaries, as the
  // sample office has them: the probe from an outer face lands on the inner face's cell boundary,
  // and only the walk through the wall's cells keeps it hidden.
  std::vector<Face> thin = roomFaces();
  const std::vector<Face> thinOuter = outerWalls(0.1f);
  thin.insert(thin.end(), thinOuter.begin(), thinOuter.end());
  const OccupancyGrid thinGrid = roomGrid(0.1);
  auto thinWalls = evaluateCoverage(meshOf(thin), inside, SurfaceKind::Wall, &thinGrid);
  ASSERT_TRUE(thinWalls) << thinWalls.message();
  EXPECT_GT(thinWalls->share, 0.999);
  const double thinOuterLen = 2 * (L + W + 0.4);
  EXPECT_NEAR(static_cast<double>(thinWalls->hidden) / (thinWalls->samples + thinWalls->hidden),
              thinOuterLen / (innerLen + thinOuterLen), 0.01);
}

TEST(MapEval, LaserHeightAgreement) {
  const OccupancyGrid grid = roomGrid();
  PointCloud c;
  for (int k = 0; k < 90; ++k) c.positions.push_back({0.005f, 0.2f + 0.03f * k, 0.25f + 0.0003f * (k % 100)});  // on wall x=0
  for (int k = 0; k < 45; ++k) c.positions.push_back({2.0f, 0.5f + 0.04f * k, 0.24f});  // mid-room
  for (int k = 0; k < 30; ++k) c.positions.push_back({0.005f, 1.0f, 1.0f});             // outside the band
  const LaserHeightStats s = laserHeightAgreement(c, grid);
  EXPECT_EQ(s.band, 135u);
  EXPECT_EQ(s.onOccupied, 90u);
  EXPECT_NEAR(s.share, 90.0 / 135.0, 1e-12);
}

TEST(MapEval, FilesRoundTripAndJson) {
  const fs::path dir = bsvr::test::scratchDir();
  const fs::path mapDir = dir / "map", truthDir = dir / "truth";
  fs::create_directories(mapDir);
  fs::create_directories(truthDir);
  const std::vector<Face> faces = roomFaces();
  bsvr::core::Model model;
  model.addMeshNode(meshOf(faces), "room");
  ASSERT_TRUE(bsvr::io::writeGltf(model, truthDir / "truth.glb"));
  ASSERT_TRUE(bsvr::io::writeMapYaml(roomGrid(), truthDir / "grid.yaml"));
  ASSERT_TRUE(bsvr::io::writeMapYaml(roomGrid(), mapDir / "grid.yaml"));
  const PointCloud cloud = sampleFaces(faces, 2000, 0.1f, 0.005, 3);
  ASSERT_TRUE(bsvr::io::writePly(cloud, mapDir / "cloud.ply"));

  auto fromFiles = evaluateMapFiles(mapDir, truthDir);
  ASSERT_TRUE(fromFiles) << fromFiles.message();
  const OccupancyGrid grid = roomGrid();
  auto inMemory = evaluateMap(cloud, meshOf(faces), &grid, &grid);
  ASSERT_TRUE(inMemory) << inMemory.message();
  EXPECT_EQ(fromFiles->cloudPoints, 12000u);
  EXPECT_EQ(fromFiles->truthTriangles, 12u);
  EXPECT_NEAR(fromFiles->distance.rms, inMemory->distance.rms, 1e-6);  // the glb's axis rotation is exact
  EXPECT_NEAR(fromFiles->distance.rms, 0.005, 0.0003);
  EXPECT_EQ(fromFiles->walls.samples, inMemory->walls.samples);
  EXPECT_EQ(fromFiles->walls.covered, inMemory->walls.covered);
  ASSERT_TRUE(fromFiles->laserMapGrid && fromFiles->laserTruthGrid);

  const std::string json = toJson(*fromFiles);
  EXPECT_NE(json.find("\"rms\""), std::string::npos);
  EXPECT_NE(json.find("\"walls\""), std::string::npos);
  EXPECT_NE(json.find("\"truth_grid\""), std::string::npos);
}

TEST(MapEval, BadInputNamesTheFile) {
  const fs::path dir = bsvr::test::scratchDir();
  const fs::path mapDir = dir / "map", truthDir = dir / "truth";
  fs::create_directories(mapDir);
  fs::create_directories(truthDir);
  bsvr::core::Model model;
  model.addMeshNode(meshOf(roomFaces()), "room");
  ASSERT_TRUE(bsvr::io::writeGltf(model, truthDir / "truth.glb"));

  auto noCloud = evaluateMapFiles(mapDir, truthDir);
  ASSERT_FALSE(noCloud);
  EXPECT_NE(noCloud.message().find("cloud.ply"), std::string::npos) << noCloud.message();
  EXPECT_NE(noCloud.message().find("missing"), std::string::npos) << noCloud.message();

  ASSERT_TRUE(bsvr::io::writePly(sampleFaces(roomFaces(), 10, 0.1f, 0.0, 1), mapDir / "cloud.ply"));
  ASSERT_TRUE(evaluateMapFiles(mapDir, truthDir));
  {
    std::ofstream f(truthDir / "truth.glb", std::ios::binary | std::ios::trunc);
    f << "glTF not really, just bytes";
  }
  auto corrupt = evaluateMapFiles(mapDir, truthDir);
  ASSERT_FALSE(corrupt);
  EXPECT_NE(corrupt.message().find("truth.glb"), std::string::npos) << corrupt.message();

  auto noDir = evaluateMapFiles(dir / "nope", truthDir);
  ASSERT_FALSE(noDir);
  EXPECT_NE(noDir.message().find("not a directory"), std::string::npos) << noDir.message();

  auto noMesh = pointToMeshDistances({{0, 0, 0}}, Mesh{});
  ASSERT_FALSE(noMesh);
  EXPECT_NE(noMesh.message().find("no triangles"), std::string::npos) << noMesh.message();
  PointCloud nan;
  nan.positions = {{0, 0, 0}, {std::nanf(""), 0, 0}};
  auto bad = evaluateMap(nan, meshOf(roomFaces()), nullptr, nullptr);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("point 1"), std::string::npos) << bad.message();
  auto empty = evaluateMap(PointCloud{}, meshOf(roomFaces()), nullptr, nullptr);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.message().find("no points"), std::string::npos) << empty.message();
}
