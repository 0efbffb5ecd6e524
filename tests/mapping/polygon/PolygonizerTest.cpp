// Plane extraction and polygonization on a synthetic room with known geometry: a floor, four walls
// (two axis-aligned, one offset, one at 53 degrees), a wall with a door (a notch from the floor) and
// a window (a hole), a small table top with too few points, and a non-planar blob (a sphere).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <set>

#include "TestSupport.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/polygon/Polygonizer.h"

namespace bsvr::mapping {
namespace {

constexpr double kSpacing = 0.01;  // point spacing, as a 1 cm voxel map
constexpr double kNoise = 0.0015;  // metres along the normal

struct Rect {
  double u0, u1, v0, v1;
};

struct TruthPlane {
  const char* what;
  glm::dvec3 origin, u, v, normal;
  double lenU, lenV;
  PlaneClass cls;
  std::vector<Rect> holes;
  double offset() const { return -glm::dot(normal, origin); }
  glm::dvec3 at(double s, double t) const { return origin + s * u + t * v; }
};

std::vector<TruthPlane> truthPlanes() {
  const glm::dvec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  const glm::dvec3 dirB(0.6, -0.8, 0.0);
  return {
      {"floor", {0, 0, 0}, X, Y, Z, 4.0, 3.0, PlaneClass::Floor, {}},
      {"wallA", {0, 0, 0}, Y, Z, X, 3.0, 2.5, PlaneClass::Wall, {{0.4, 1.3, -1.0, 2.0}, {1.8, 2.6, 1.0, 1.8}}},
      {"wallB", {2.5, 3.0, 0}, dirB, Z, glm::dvec3(-0.8, -0.6, 0.0), 2.5, 2.5, PlaneClass::Wall, {}},
      {"wallC", {0, 3, 0}, X, Z, -Y, 2.5, 2.5, PlaneClass::Wall, {}},
      {"wallD", {0, 0, 0}, X, Z, Y, 4.0, 2.5, PlaneClass::Wall, {}},
  };
}
const glm::dvec3 kSphereCentre(1.5, 1.5, 0.8);
constexpr double kSphereRadius = 0.3;
const Rect kTable{2.6, 3.1, 0.3, 0.8};
constexpr double kTableZ = 0.75;

glm::u8vec3 colourOf(const TruthPlane& p, double s) {
  if (std::string(p.what) == "wallA") return s < 1.5 ? glm::u8vec3(220, 40, 40) : glm::u8vec3(40, 40, 220);
  if (std::string(p.what) == "floor") return {128, 128, 128};
  return {60, 180, 60};
}

struct Scene {
  core::PointCloud cloud;
  std::size_t spherePoints = 0, tablePoints = 0, planarPoints = 0;
};

Scene makeScene() {
  Scene scene;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, kNoise);
  std::uniform_real_distribution<double> jitter(-0.3 * kSpacing, 0.3 * kSpacing);
  auto add = [&](const glm::dvec3& p, const glm::dvec3& n, glm::u8vec3 c) {
    scene.cloud.positions.emplace_back(p);
    scene.cloud.normals.emplace_back(n);
    scene.cloud.colors.push_back(c);
  };
  for (const TruthPlane& p : truthPlanes()) {
    for (double s = 0.5 * kSpacing; s < p.lenU; s += kSpacing)
      for (double t = 0.5 * kSpacing; t < p.lenV; t += kSpacing) {
        bool inHole = false;
        for (const Rect& h : p.holes) inHole |= s > h.u0 && s < h.u1 && t > h.v0 && t < h.v1;
        if (inHole) continue;
        add(p.at(s + jitter(rng), t + jitter(rng)) + noise(rng) * p.normal, p.normal, colourOf(p, s));
        ++scene.planarPoints;
      }
  }
  for (double x = kTable.u0; x < kTable.u1; x += 0.02)
    for (double y = kTable.v0; y < kTable.v1; y += 0.02) {
      add({x, y, kTableZ + noise(rng)}, {0, 0, 1}, {150, 100, 50});
      ++scene.tablePoints;
    }
  // Fibonacci sphere at about the same density.
  const int n = static_cast<int>(4.0 * std::numbers::pi * kSphereRadius * kSphereRadius / (kSpacing * kSpacing));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    const glm::dvec3 d(r * std::cos(phi), r * std::sin(phi), z);
    add(kSphereCentre + kSphereRadius * d, d, {200, 200, 0});
    ++scene.spherePoints;
  }
  return scene;
}

struct Fixture {
  Scene scene = makeScene();
  PolygonMap map;
  Fixture() {
    core::SilentProgress progress;
    PolygonOptions options;
    options.residualVoxelSize = 0.0;  // every residual point kept, for exact accounting
    auto r = polygonize(scene.cloud, options, progress);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.message());
    if (r.ok()) map = std::move(*r);
  }
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// The extracted plane matching a truth plane (sign-agnostic when signed is false), or null.
const PolygonPlane* match(const PolygonMap& map, const TruthPlane& t, bool signedNormal = true) {
  for (const PolygonPlane& p : map.planes) {
    double dot = glm::dot(p.normal(), t.normal);
    double d = p.plane.w;
    if (!signedNormal && dot < 0.0) {
      dot = -dot;
      d = -d;
    }
    if (dot > std::cos(1.0 * std::numbers::pi / 180.0) && std::abs(d - t.offset()) < 0.005) return &p;
  }
  return nullptr;
}

glm::dvec2 toPlane(const PolygonPlane& p, const glm::dvec3& x) {
  return {glm::dot(x - p.origin, p.u), glm::dot(x - p.origin, p.v)};
}

double ringArea(const std::vector<glm::dvec2>& r) {
  double a = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto& p = r[i];
    const auto& q = r[(i + 1) % r.size()];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

bool inRing(const glm::dvec2& p, const std::vector<glm::dvec2>& ring) {
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    if ((ring[i].y > p.y) != (ring[j].y > p.y) &&
        p.x < (ring[j].x - ring[i].x) * (p.y - ring[i].y) / (ring[j].y - ring[i].y) + ring[i].x)
      in = !in;
  return in;
}

bool inPolygon(const glm::dvec2& p, const Polygon2& poly) {
  if (!inRing(p, poly.outer)) return false;
  for (const auto& h : poly.holes)
    if (inRing(p, h)) return false;
  return true;
}

bool properCross(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c, const glm::dvec2& d) {
  auto cross = [](const glm::dvec2& o, const glm::dvec2& p, const glm::dvec2& q) {
    return (p.x - o.x) * (q.y - o.y) - (p.y - o.y) * (q.x - o.x);
  };
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

// Edges of all rings, brute force: no two non-adjacent edges cross.
bool noCrossings(const Polygon2& poly) {
  std::vector<const std::vector<glm::dvec2>*> rings{&poly.outer};
  for (const auto& h : poly.holes) rings.push_back(&h);
  for (std::size_t r1 = 0; r1 < rings.size(); ++r1)
    for (std::size_t r2 = r1; r2 < rings.size(); ++r2) {
      const auto& A = *rings[r1];
      const auto& B = *rings[r2];
      for (std::size_t i = 0; i < A.size(); ++i)
        for (std::size_t j = (r1 == r2 ? i + 1 : 0); j < B.size(); ++j) {
          if (r1 == r2 && (j == i + 1 || (i == 0 && j == A.size() - 1))) continue;
          if (properCross(A[i], A[(i + 1) % A.size()], B[j], B[(j + 1) % B.size()])) return false;
        }
    }
  return true;
}

TEST(Polygonizer, FindsTheKnownPlanesWithTheirClasses) {
  const auto& f = fixture();
  ASSERT_FALSE(f.map.planes.empty());
  EXPECT_EQ(f.map.planes.size(), truthPlanes().size());
  for (const TruthPlane& t : truthPlanes()) {
    const PolygonPlane* p = match(f.map, t);
    ASSERT_NE(p, nullptr) << t.what << " not found within 1 degree and 5 mm";
    EXPECT_EQ(p->planeClass, t.cls) << t.what;
    // The noise is 1.5 mm: the fit RMS must be close to it.
    EXPECT_NEAR(p->rms, kNoise, 0.5 * kNoise) << t.what;
    EXPECT_EQ(p->name.rfind(toString(t.cls), 0), 0u) << p->name;
  }
  EXPECT_FALSE(f.map.normalsComputed);
  EXPECT_EQ(f.map.inputPoints, f.scene.cloud.size());
}

TEST(Polygonizer, WallHasTheWindowAsHoleAndTheDoorAsNotch) {
  const auto& f = fixture();
  const TruthPlane wall = truthPlanes()[1];
  const PolygonPlane* p = match(f.map, wall);
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->polygons.size(), 1u);
  const Polygon2& poly = p->polygons[0];
  ASSERT_EQ(poly.holes.size(), 1u);
  // Boundary quantisation: each edge may be off by up to one raster cell (2 cm).
  const double cell = PolygonOptions{}.cellSize;
  const double windowArea = 0.8 * 0.8;
  EXPECT_NEAR(std::abs(ringArea(poly.holes[0])), windowArea, 3.2 * cell);
  const double wallArea = 3.0 * 2.5 - 0.9 * 2.0 - windowArea;
  EXPECT_NEAR(poly.area(), wallArea, (15.0 + 3.2) * cell);
  EXPECT_NEAR(p->area, poly.area(), 1e-9);
  // Door and window centres are open, the wall beside them is not.
  EXPECT_FALSE(inPolygon(toPlane(*p, wall.at(0.85, 1.0)), poly)) << "door filled over";
  EXPECT_FALSE(inPolygon(toPlane(*p, wall.at(2.2, 1.4)), poly)) << "window filled over";
  EXPECT_TRUE(inRing(toPlane(*p, wall.at(2.2, 1.4)), poly.outer)) << "window must be a hole, not a notch";
  EXPECT_TRUE(inPolygon(toPlane(*p, wall.at(1.55, 1.0)), poly));
  EXPECT_TRUE(inPolygon(toPlane(*p, wall.at(0.2, 0.5)), poly));
  EXPECT_TRUE(inPolygon(toPlane(*p, wall.at(0.85, 2.25)), poly)) << "lintel above the door missing";
  // Full rectangles stay whole: floor area within the same quantisation.
  const PolygonPlane* floor = match(f.map, truthPlanes()[0]);
  ASSERT_NE(floor, nullptr);
  EXPECT_NEAR(floor->area, 12.0, 14.0 * cell);
}

TEST(Polygonizer, PolygonsAreValidAndTheirTrianglesCoverThem) {
  const auto& f = fixture();
  for (const PolygonPlane& p : f.map.planes) {
    double polyArea = 0.0;
    for (const Polygon2& poly : p.polygons) {
      EXPECT_GT(ringArea(poly.outer), 0.0) << p.name << ": outer ring not counter-clockwise";
      for (const auto& h : poly.holes) {
        EXPECT_LT(ringArea(h), 0.0) << p.name << ": hole not clockwise";
        for (const auto& v : h) EXPECT_TRUE(inRing(v, poly.outer)) << p.name << ": hole vertex outside the outer ring";
      }
      EXPECT_TRUE(noCrossings(poly)) << p.name << ": self-intersecting polygon";
      polyArea += poly.area();
    }
    const core::Mesh& m = p.mesh;
    ASSERT_TRUE(m.validate().ok()) << p.name;
    ASSERT_GT(m.triangleCount(), 0u);
    double triArea = 0.0;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
      const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
      const glm::dvec3 cr = glm::cross(b - a, c - a);
      EXPECT_GE(glm::dot(cr, p.normal()), 0.0) << p.name << ": triangle wound against the plane normal";
      triArea += 0.5 * glm::length(cr);
    }
    EXPECT_NEAR(triArea, polyArea, 1e-3 * polyArea) << p.name << ": triangles do not tile the polygons";
    for (const glm::vec3& v : m.positions)
      EXPECT_LT(std::abs(glm::dot(glm::dvec3(v), p.normal()) + p.plane.w), 1e-4) << p.name << ": vertex off the plane";
  }
}

TEST(Polygonizer, ResidualHoldsTheBlobAndTheDroppedPlane) {
  const auto& f = fixture();
  std::size_t sphere = 0, table = 0, planar = 0;
  for (const glm::vec3& q : f.map.residual.positions) {
    const glm::dvec3 x(q);
    const double r = glm::length(x - kSphereCentre);
    if (std::abs(r - kSphereRadius) < 0.01) {
      ++sphere;
    } else if (std::abs(x.z - kTableZ) < 0.01 && x.x > kTable.u0 - 0.01 && x.x < kTable.u1 + 0.01) {
      ++table;
    } else {
      ++planar;
    }
  }
  EXPECT_GE(sphere, static_cast<std::size_t>(0.95 * f.scene.spherePoints));
  EXPECT_EQ(table, f.scene.tablePoints) << "the too-small table top must go to the residual";
  EXPECT_LE(planar, static_cast<std::size_t>(0.01 * f.scene.planarPoints)) << "wall/floor points leaked";
  EXPECT_GE(f.map.droppedPlanes, 1u);
  EXPECT_GE(f.map.droppedPlanePoints, f.scene.tablePoints / 2);
  std::size_t inliers = 0;
  for (const auto& p : f.map.planes) inliers += p.inliers;
  EXPECT_EQ(inliers + f.map.residual.size(), f.scene.cloud.size());
  EXPECT_EQ(f.map.residualInputPoints, f.map.residual.size());
  EXPECT_EQ(f.map.residual.colors.size(), f.map.residual.size());
  EXPECT_EQ(f.map.residual.normals.size(), f.map.residual.size());
}

TEST(Polygonizer, ResidualIsAveragedPerVoxel) {
  const auto& f = fixture();
  PolygonOptions options;
  options.residualVoxelSize = 0.03;
  core::SilentProgress progress;
  auto r = polygonize(f.scene.cloud, options, progress);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->residualInputPoints, f.map.residual.size());
  // The sphere (1.13 m^2 at 1 cm) in 3 cm voxels: roughly a ninth of its points, a few times more
  // for the voxels it only grazes; each average still lies near the surface (within a voxel).
  EXPECT_LT(r->residual.size(), f.map.residual.size() / 3);
  EXPECT_GT(r->residual.size(), f.map.residual.size() / 15);
  std::size_t nearSphere = 0;
  for (const glm::vec3& q : r->residual.positions)
    nearSphere += std::abs(glm::length(glm::dvec3(q) - kSphereCentre) - kSphereRadius) < 0.03;
  EXPECT_GT(nearSphere, r->residual.size() * 8 / 10);
  ASSERT_EQ(r->residual.normals.size(), r->residual.size());
  for (const glm::vec3& n : r->residual.normals) EXPECT_NEAR(glm::length(n), 1.0f, 1e-4f);
}

// Texture colour at a point of a plane's mesh: barycentric uv in the containing triangle.
glm::ivec3 textureAt(const PolygonPlane& p, const glm::dvec3& x) {
  const core::Mesh& m = p.mesh;
  const glm::dvec2 q = toPlane(p, x);
  for (const core::Submesh& sub : m.submeshes)
    for (std::uint32_t k = sub.firstIndex; k < sub.firstIndex + sub.indexCount; k += 3) {
      const std::uint32_t i0 = m.indices[k], i1 = m.indices[k + 1], i2 = m.indices[k + 2];
      const glm::dvec2 a = toPlane(p, glm::dvec3(m.positions[i0])), b = toPlane(p, glm::dvec3(m.positions[i1])),
                       c = toPlane(p, glm::dvec3(m.positions[i2]));
      const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
      const double l1 = ((q.x - a.x) * (c.y - a.y) - (c.x - a.x) * (q.y - a.y)) / det;
      const double l2 = ((b.x - a.x) * (q.y - a.y) - (q.x - a.x) * (b.y - a.y)) / det;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      const glm::dvec2 uv = glm::dvec2(m.uvs[i0]) * (1 - l1 - l2) + glm::dvec2(m.uvs[i1]) * l1 + glm::dvec2(m.uvs[i2]) * l2;
      const core::Material& mat = m.materials[static_cast<std::size_t>(sub.material)];
      if (mat.baseColorTexture < 0) return {-1, -1, -1};
      const core::ImageU8& img = m.textures[static_cast<std::size_t>(mat.baseColorTexture)].image;
      const int px = std::clamp(static_cast<int>(uv.x * img.width), 0, img.width - 1);
      const int py = std::clamp(static_cast<int>(uv.y * img.height), 0, img.height - 1);
      return {img.at(px, py, 0), img.at(px, py, 1), img.at(px, py, 2)};
    }
  return {-1, -1, -1};
}

TEST(Polygonizer, TextureIsBakedFromThePointColours) {
  const auto& f = fixture();
  const TruthPlane wall = truthPlanes()[1];
  const PolygonPlane* p = match(f.map, wall);
  ASSERT_NE(p, nullptr);
  ASSERT_FALSE(p->mesh.textures.empty());
  ASSERT_EQ(p->mesh.uvs.size(), p->mesh.positions.size());
  const core::ImageU8& img = p->mesh.textures[0].image;
  // One texel per centimetre over the piece (3 m x 2.5 m, plus the boundary offset).
  EXPECT_NEAR(img.width, 300, 6);
  EXPECT_NEAR(img.height, 250, 6);
  const glm::ivec3 red = textureAt(*p, wall.at(0.2, 1.0));
  const glm::ivec3 blue = textureAt(*p, wall.at(2.9, 0.5));
  EXPECT_NEAR(red.x, 220, 10);
  EXPECT_NEAR(red.z, 40, 10);
  EXPECT_NEAR(blue.x, 40, 10);
  EXPECT_NEAR(blue.z, 220, 10);
}

TEST(Polygonizer, ComputesNormalsWhenTheCloudHasNone) {
  Scene scene = makeScene();
  scene.cloud.normals.clear();
  core::SilentProgress progress;
  auto r = polygonize(scene.cloud, PolygonOptions{}, progress);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->normalsComputed);
  for (const TruthPlane& t : truthPlanes()) {
    const PolygonPlane* p = match(*r, t, false);
    ASSERT_NE(p, nullptr) << t.what;
    EXPECT_EQ(p->planeClass, t.cls) << t.what;
  }
  EXPECT_TRUE(r->residual.normals.empty());
}

TEST(Polygonizer, BadInputFailsClearly) {
  core::SilentProgress progress;
  auto empty = polygonize(core::PointCloud{}, PolygonOptions{}, progress);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.message().find("mapping::polygonize(): the cloud is empty"), std::string::npos) << empty.message();

  core::PointCloud broken;
  broken.positions = {{0, 0, 0}, {1, 0, 0}};
  broken.colors = {{1, 2, 3}};
  auto bad = polygonize(broken, PolygonOptions{}, progress);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("mapping::polygonize()"), std::string::npos);

  // A blob alone has no plane.
  core::PointCloud blob;
  std::mt19937 rng(3);
  std::normal_distribution<float> g(0.0f, 0.2f);
  for (int i = 0; i < 20000; ++i) blob.positions.emplace_back(g(rng), g(rng), g(rng));
  auto none = polygonize(blob, PolygonOptions{}, progress);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("no plan"), std::string::npos) << none.message();

  PolygonOptions zero;
  zero.voxelSize = 0.0;
  EXPECT_FALSE(polygonize(fixture().scene.cloud, zero, progress).ok());
}

TEST(Polygonizer, HonoursCancellation) {
  core::SilentProgress progress;
  progress.cancel();
  auto r = polygonize(fixture().scene.cloud, PolygonOptions{}, progress);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("cancelled"), std::string::npos);
}

TEST(Polygonizer, FilesRoundTrip) {
  const auto& f = fixture();
  const auto dir = test::scratchDir();
  ASSERT_TRUE(writePolygonMap(f.map, dir).ok());
  auto model = io::readGltf(dir / "polygons.glb");
  ASSERT_TRUE(model.ok()) << model.message();
  ASSERT_EQ(model->nodes.size(), f.map.planes.size());
  EXPECT_EQ(model->triangleCount(), f.map.triangleCount());
  for (std::size_t i = 0; i < f.map.planes.size(); ++i) {
    const PolygonPlane& p = f.map.planes[i];
    auto it = std::find_if(model->nodes.begin(), model->nodes.end(), [&](const core::Node& n) { return n.name == p.name; });
    ASSERT_NE(it, model->nodes.end()) << p.name;
    const auto extras = nlohmann::json::parse(it->extrasJson);
    EXPECT_EQ(extras.at("class").get<std::string>(), toString(p.planeClass));
    EXPECT_EQ(extras.at("points").get<std::size_t>(), p.inliers);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(extras.at("plane")[static_cast<std::size_t>(k)].get<double>(), p.plane[k], 1e-5);
    EXPECT_NEAR(extras.at("area_m2").get<double>(), p.area, 1e-5);
    EXPECT_NEAR(extras.at("rms_m").get<double>(), p.rms, 1e-6);
    ASSERT_GE(it->mesh, 0);
    EXPECT_FALSE(model->meshes[static_cast<std::size_t>(it->mesh)].textures.empty()) << p.name;
  }
  auto residual = io::readPly(dir / "residual.ply");
  ASSERT_TRUE(residual.ok()) << residual.message();
  EXPECT_EQ(residual->size(), f.map.residual.size());
  std::ifstream js(dir / "polygons.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j.at("planes").get<std::size_t>(), f.map.planes.size());
  EXPECT_EQ(j.at("triangles").get<std::size_t>(), f.map.triangleCount());
  EXPECT_EQ(j.at("classes").at("wall").at("planes").get<int>(), 4);
  EXPECT_TRUE(j.at("timings_s").contains("total"));
  EXPECT_FALSE(std::filesystem::exists(dir / "polygons.json.tmp"));
  EXPECT_FALSE(writePolygonMap(f.map, dir / "missing").ok());
}

TEST(Polygonizer, EvaluationAgainstTheTruthRoom) {
  const auto& f = fixture();
  // The truth: the five full rectangles (wall A without its openings, so the openings count as uncovered).
  core::Mesh truth;
  for (const TruthPlane& t : truthPlanes()) {
    const auto base = static_cast<std::uint32_t>(truth.positions.size());
    for (auto [s, u] : {std::pair{0.0, 0.0}, {t.lenU, 0.0}, {t.lenU, t.lenV}, {0.0, t.lenV}})
      truth.positions.emplace_back(t.at(s, u));
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) truth.indices.push_back(base + k);
  }
  auto ev = evaluatePolygonMap(f.map, truth, nullptr, 0.02);
  ASSERT_TRUE(ev.ok()) << ev.message();
  EXPECT_GT(ev->samples, 10000u);
  EXPECT_LT(ev->surface.rms, 0.004);  // polygons sit on the fitted planes, < 1 mm off the truth, bar the edges
  EXPECT_EQ(ev->surface.outliers, 0u);
  // Walls between z = 0.1 and 2.4: total 27.6 m^2, of which the door (0.9 x 1.9) and window (0.64) are open.
  const double expected = 1.0 - (0.9 * 1.9 + 0.64) / 27.6;
  EXPECT_NEAR(ev->walls.share, expected, 0.02);
  EXPECT_GT(ev->floor.share, 0.97);
  EXPECT_GT(ev->reduction, 10.0);
  EXPECT_EQ(ev->triangles, f.map.triangleCount());
}

}  // namespace
}  // namespace bsvr::mapping
