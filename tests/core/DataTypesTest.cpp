#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <limits>

#include "bsvr/core/Image.h"
#include "bsvr/core/Mesh.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Progress.h"
#include "bsvr/core/Result.h"

using namespace bsvr::core;

TEST(Result, HoldsValueOrError) {
  Result<int> ok = 3;
  ASSERT_TRUE(ok);
  EXPECT_EQ(*ok, 3);
  Result<int> bad = fail("reader(): {}: field '{}' missing", "a.yaml", "resolution");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.message(), "reader(): a.yaml: field 'resolution' missing");
  Status s;
  EXPECT_TRUE(s);
  Status e = fail("nope");
  EXPECT_FALSE(e);
}

TEST(ResultDeathTest, ValueOfErrorAssertsWithFunctionName) {
  Result<int> bad = fail("broken input");
  EXPECT_DEATH((void)bad.value(), "assertion failed in .*value.*broken input");
}

TEST(DepthImage16, MetresRoundTripAndInvalidValues) {
  ImageF m(4, 1, 1);
  m.data = {1.0f, 0.0f, std::numeric_limits<float>::quiet_NaN(), 2.5f};
  const DepthImage16 d = DepthImage16::fromMetres(m, 5000.0);
  EXPECT_EQ(d.raw.data[0], 5000);
  EXPECT_EQ(d.raw.data[1], 0);
  EXPECT_EQ(d.raw.data[2], 0);  // NaN -> no measurement
  EXPECT_EQ(d.raw.data[3], 12500);
  const ImageF back = d.toMetres();
  EXPECT_FLOAT_EQ(back.data[0], 1.0f);
  EXPECT_FLOAT_EQ(back.data[3], 2.5f);
  ImageF far(1, 1, 1, 100.0f);  // beyond 65535 / 5000 m
  EXPECT_EQ(DepthImage16::fromMetres(far).raw.data[0], 0);
}

TEST(PointCloud, ValidateCatchesMismatchAndNaN) {
  PointCloud c;
  c.positions = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_TRUE(c.validate());
  c.colors = {{255, 0, 0}};
  EXPECT_FALSE(c.validate());
  c.colors.push_back({0, 255, 0});
  c.positions[1].y = std::nanf("");
  const Status s = c.validate();
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("point 1"), std::string::npos);
}

TEST(Mesh, ComputeNormalsAndAppend) {
  Mesh quad;
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.materials.push_back({});
  quad.computeNormals();
  for (const auto& n : quad.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);
  Mesh merged;
  merged.append(quad);
  glm::mat4 shift(1.0f);
  shift[3] = glm::vec4(0, 0, 2, 1);
  merged.append(quad, shift);
  EXPECT_EQ(merged.vertexCount(), 8u);
  EXPECT_EQ(merged.triangleCount(), 4u);
  ASSERT_EQ(merged.submeshes.size(), 2u);
  EXPECT_EQ(merged.submeshes[1].material, 1);
  EXPECT_FLOAT_EQ(merged.positions[4].z, 2.0f);
  EXPECT_TRUE(merged.validate());
  merged.indices.push_back(99);
  EXPECT_FALSE(merged.validate());
}

TEST(Model, WorldTransformsFollowHierarchy) {
  Model m;
  Mesh tri;
  tri.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tri.indices = {0, 1, 2};
  const int root = m.addMeshNode(tri, "root");
  glm::mat4 t(1.0f);
  t[3] = glm::vec4(10, 0, 0, 1);
  m.nodes[root].local = t;
  Node child;
  child.name = "child";
  child.mesh = 0;
  child.local = t;
  m.nodes.push_back(child);
  m.nodes[root].children.push_back(1);
  ASSERT_TRUE(m.validate());
  const auto w = m.worldTransforms();
  EXPECT_FLOAT_EQ(w[1][3].x, 20.0f);
  const Mesh flat = m.flatten();
  EXPECT_EQ(flat.triangleCount(), 2u);
  EXPECT_EQ(m.triangleCount(), 2u);
}

TEST(OccupancyGrid, StatesFollowMapServerThresholds) {
  OccupancyGrid g(10, 5, 0.05, Pose::fromXYYaw(-1.0, -2.0, 0.0));
  EXPECT_EQ(g.state(0, 0), CellState::Unknown);  // prior p = 0.5
  g.setProbability(1, 0, 0.9);
  g.setProbability(2, 0, 0.1);
  EXPECT_EQ(g.state(1, 0), CellState::Occupied);
  EXPECT_EQ(g.state(2, 0), CellState::Free);
  const auto c = g.counts();
  EXPECT_EQ(c.occupied, 1u);
  EXPECT_EQ(c.free, 1u);
  EXPECT_EQ(c.unknown, 48u);
}

TEST(OccupancyGrid, WorldCellRoundTripWithRotatedOrigin) {
  OccupancyGrid g(100, 80, 0.05, Pose::fromXYYaw(3.0, 1.0, 0.3));
  for (int y = 0; y < 80; y += 7)
    for (int x = 0; x < 100; x += 9) {
      int cx = -1, cy = -1;
      ASSERT_TRUE(g.worldToCell(g.cellCentre(x, y), cx, cy));
      EXPECT_EQ(cx, x);
      EXPECT_EQ(cy, y);
    }
  int cx, cy;
  EXPECT_FALSE(g.worldToCell({-100.0, 0.0}, cx, cy));
}

TEST(Progress, CountsAndCancels) {
  SilentProgress p;
  p.begin("work", 10);
  p.step(3);
  EXPECT_EQ(p.done(), 3u);
  EXPECT_FALSE(p.cancelled());
  p.cancel();
  EXPECT_TRUE(p.cancelled());
  p.end();
  EXPECT_EQ(p.done(), 10u);
}

TEST(PointCloud, MortonOrderIsAPermutationThatKeepsNeighboursClose) {
  // A 16^3 lattice shuffled: Morton order must visit every point once and step mostly to neighbours.
  std::vector<glm::vec3> pts;
  for (int z = 0; z < 16; ++z)
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) pts.emplace_back(x, y, z);
  std::vector<glm::vec3> shuffled;
  for (std::size_t i = 0; i < pts.size(); ++i) shuffled.push_back(pts[(i * 2654435761u) % pts.size()]);
  const auto order = mortonOrder(shuffled);
  ASSERT_EQ(order.size(), shuffled.size());
  std::vector<char> seen(order.size(), 0);
  for (auto i : order) {
    ASSERT_LT(i, order.size());
    EXPECT_FALSE(seen[i]);
    seen[i] = 1;
  }
  double stepSum = 0;
  for (std::size_t i = 1; i < order.size(); ++i) stepSum += glm::length(shuffled[order[i]] - shuffled[order[i - 1]]);
  EXPECT_LT(stepSum / (order.size() - 1), 1.5);  // a Z-curve's mean step on a lattice is ~1.2 cells
  EXPECT_TRUE(mortonOrder({}).empty());
}

TEST(OccupancyGrid, CastRayStopsAtTheFirstOccupiedCell) {
  OccupancyGrid g(40, 20, 0.1, Pose::fromXYYaw(-1.0, -1.0, 0.0));  // covers x in [-1, 3), y in [-1, 1)
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 40; ++x) g.setProbability(x, y, 0.05);  // free
  for (int y = 0; y < 20; ++y) g.setProbability(30, y, 0.95);   // a wall at x in [2.0, 2.1)
  const GridRayHit h = castRay(g, {0.05, 0.03}, {1.0, 0.0}, 10.0);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.x, 30);
  EXPECT_NEAR(h.distance, 1.95, 1e-9);
  // Diagonal: hits the wall where the line x = 2.0 is crossed.
  const GridRayHit d = castRay(g, {0.0, -0.5}, {1.0, 0.5}, 10.0);
  ASSERT_TRUE(d.hit);
  EXPECT_NEAR(d.distance, std::hypot(2.0, 1.0), 1e-9);
  // Range limit and leaving the grid.
  const GridRayHit shortRay = castRay(g, {0.05, 0.0}, {1.0, 0.0}, 1.0);
  EXPECT_FALSE(shortRay.hit);
  EXPECT_NEAR(shortRay.distance, 1.0, 1e-9);
  const GridRayHit away = castRay(g, {0.05, 0.0}, {-1.0, 0.0}, 10.0);
  EXPECT_FALSE(away.hit);
  // Unknown cells block only when asked.
  g.setProbability(15, 10, 0.5);
  EXPECT_FALSE(castRay(g, {0.0, 0.05}, {1.0, 0.0}, 1.0).hit);
  EXPECT_TRUE(castRay(g, {0.0, 0.05}, {1.0, 0.0}, 1.0, true).hit);
}
