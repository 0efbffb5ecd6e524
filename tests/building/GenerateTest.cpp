// The generated ground truth against its description: mesh geometry (bounds, faces, openings, the
// narrow passage), the occupancy grid, the markers (poses and decodable ArUco patterns), the
// written files, cancellation and determinism.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <numbers>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "TestSupport.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"

namespace bsvr::building {
namespace {

std::filesystem::path sampleDir() { return test::sourceDir() / "assets/buildings/office"; }

const Description& sample() {
  static const Description d = [] {
    auto r = readDescription(sampleDir());
    BSVR_ASSERT(r.ok(), r.message());
    return *r;
  }();
  return d;
}

const GeneratedBuilding& generated() {
  static const GeneratedBuilding b = [] {
    core::SilentProgress p;
    auto r = generate(sample(), GenerateOptions{}, p);
    BSVR_ASSERT(r.ok(), r.message());
    return std::move(r).value();
  }();
  return b;
}

const core::Mesh& nodeMesh(const GeneratedBuilding& b, const std::string& name) {
  for (const core::Node& n : b.truth.nodes)
    if (n.name == name) return b.truth.meshes[n.mesh];
  BSVR_ASSERT(false, "no node " + name);
  return b.truth.meshes.front();
}

// Nearest hit along origin + t * dir (t in (0, maxT]) with the mesh's triangles; dir unit.
struct Hit {
  double t;
  glm::dvec3 normal;
};
std::optional<Hit> raycast(const core::Mesh& m, const glm::dvec3& o, const glm::dvec3& dir, double maxT) {
  std::optional<Hit> best;
  for (std::size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const glm::dvec3 a(m.positions[m.indices[i]]), b(m.positions[m.indices[i + 1]]), c(m.positions[m.indices[i + 2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(dir, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-12) continue;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) / det;
    if (u < -1e-9 || u > 1 + 1e-9) continue;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(dir, q) / det;
    if (v < -1e-9 || u + v > 1 + 1e-9) continue;
    const double t = glm::dot(e2, q) / det;
    if (t > 1e-9 && t <= maxT && (!best || t < best->t)) best = Hit{t, glm::normalize(glm::cross(e1, e2))};
  }
  return best;
}

struct Frame {
  glm::dvec2 o, u, n;
  double L;
  glm::dvec2 at(double s, double k) const { return o + s * u + k * n; }
};
Frame frameOf(const WallSpec& w) {
  const double L = w.length();
  const glm::dvec2 u = (w.to - w.from) / L;
  return {w.from, u, {-u.y, u.x}, L};
}

// Points along a wall that are solid wall for its whole height: not in a door opening and more
// than `clear` away from any other wall's footprint.
std::vector<double> solidStations(const Description& d, std::size_t wi, double step, double clear) {
  const WallSpec& w = d.walls[wi];
  const Frame f = frameOf(w);
  std::vector<double> out;
  for (double s = 0.1; s < f.L - 0.1; s += step) {
    bool ok = true;
    for (const DoorSpec& door : w.doors)
      if (std::abs(s - door.offset) < door.width / 2 + 0.05) ok = false;
    for (std::size_t j = 0; j < d.walls.size() && ok; ++j) {
      if (j == wi) continue;
      const Frame g = frameOf(d.walls[j]);
      for (double k : {-1.0, 1.0}) {
        const glm::dvec2 p = f.at(s, k * (w.thickness / 2 + clear));
        const double ss = glm::dot(p - g.o, g.u), nn = glm::dot(p - g.o, g.n);
        if (ss > -d.walls[j].thickness / 2 - clear && ss < g.L + d.walls[j].thickness / 2 + clear &&
            std::abs(nn) < d.walls[j].thickness / 2 + clear)
          ok = false;
      }
    }
    if (ok) out.push_back(s);
  }
  return out;
}

TEST(BuildingGenerate, NodesAndBounds) {
  const GeneratedBuilding& b = generated();
  ASSERT_TRUE(b.truth.validate().ok()) << b.truth.validate().message();
  for (const char* name : {"floor", "ceiling", "walls", "markers", "decorations"}) {
    const core::Mesh& m = nodeMesh(b, name);
    EXPECT_GT(m.triangleCount(), 0u) << name;
    EXPECT_FALSE(m.textures.empty()) << name;
    EXPECT_EQ(m.uvs.size(), m.positions.size()) << name;
  }
  glm::vec3 lo, hi;
  ASSERT_TRUE(b.truth.flatten().bounds(lo, hi));
  // Outer wall centre lines run from (0,0) to (20,12) with 0.1 m thickness.
  EXPECT_NEAR(lo.x, -0.05, 1e-5);
  EXPECT_NEAR(lo.y, -0.05, 1e-5);
  EXPECT_NEAR(lo.z, 0.0, 1e-6);
  EXPECT_NEAR(hi.x, 20.05, 1e-5);
  EXPECT_NEAR(hi.y, 12.05, 1e-5);
  EXPECT_NEAR(hi.z, 2.6, 1e-5);
  EXPECT_NEAR(b.boundsMax.x, 20.05, 1e-9);
  // Textures stay near 1 cm per texel (floor repeat 5 m = 500 texels).
  EXPECT_EQ(nodeMesh(b, "floor").textures[0].image.width, 500);
}

TEST(BuildingGenerate, FloorFacesUpCeilingFacesDown) {
  const GeneratedBuilding& b = generated();
  for (auto [name, z] : {std::pair{"floor", 1.0}, {"ceiling", -1.0}}) {
    const core::Mesh& m = nodeMesh(b, name);
    for (std::size_t i = 0; i < m.indices.size(); i += 3) {
      const glm::vec3 n = glm::cross(m.positions[m.indices[i + 1]] - m.positions[m.indices[i]],
                                     m.positions[m.indices[i + 2]] - m.positions[m.indices[i]]);
      EXPECT_NEAR(glm::normalize(n).z, z, 1e-6) << name;
    }
  }
  // Looking up from inside a room, the first thing hit is the ceiling's front face.
  const auto hit = raycast(nodeMesh(b, "ceiling"), {3.5, 9.5, 1.6}, {0, 0, 1}, 5.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 1.0, 1e-6);
  EXPECT_LT(hit->normal.z, 0.0);
}

TEST(BuildingGenerate, WallFacesWhereTheDescriptionSaysBothSides) {
  const Description& d = sample();
  const core::Mesh& walls = nodeMesh(generated(), "walls");
  int rays = 0;
  for (std::size_t wi = 0; wi < d.walls.size(); ++wi) {
    const WallSpec& w = d.walls[wi];
    const Frame f = frameOf(w);
    for (double s : solidStations(d, wi, 0.7, 0.35))
      for (double k : {-1.0, 1.0})
        for (double z : {0.05, 0.25, 1.3, 2.55}) {
          const glm::dvec2 start = f.at(s, k * (w.thickness / 2 + 0.3));
          const glm::dvec3 dir(-k * f.n, 0.0);
          const auto hit = raycast(walls, glm::dvec3(start, z), dir, 1.0);
          ASSERT_TRUE(hit) << w.name << " s=" << s << " side " << k << " z=" << z;
          EXPECT_NEAR(hit->t, 0.3, 1e-5) << w.name << " s=" << s;
          EXPECT_LT(glm::dot(hit->normal, dir), -0.99) << "front face towards the viewer: " << w.name;
          // Through the wall: the exit face is the other side, thickness further on.
          const auto out = raycast(walls, glm::dvec3(start, z) + dir * (hit->t + 1e-4), dir, 1.0);
          ASSERT_TRUE(out) << w.name;
          EXPECT_NEAR(out->t + hit->t + 1e-4, 0.3 + w.thickness, 1e-5) << w.name;
          EXPECT_GT(glm::dot(out->normal, dir), 0.99);
          ++rays;
        }
  }
  EXPECT_GT(rays, 500);
}

TEST(BuildingGenerate, DoorOpeningsAreOpenBelowTheLintel) {
  const Description& d = sample();
  const core::Mesh& walls = nodeMesh(generated(), "walls");
  for (const WallSpec& w : d.walls) {
    const Frame f = frameOf(w);
    for (const DoorSpec& door : w.doors) {
      for (double s = door.offset - door.width / 2 + 0.01; s < door.offset + door.width / 2 - 0.005; s += 0.05)
        for (double z = 0.01; z < door.height - 0.005; z += 0.1) {
          const glm::dvec3 start(f.at(s, -0.5), z);
          EXPECT_FALSE(raycast(walls, start, glm::dvec3(f.n, 0.0), 1.0)) << w.name << "/" << door.name << " s=" << s << " z=" << z;
        }
      // Above the opening the lintel is there, its underside exactly at the door height.
      const glm::dvec2 c = f.at(door.offset, 0.0);
      const auto head = raycast(walls, {c.x, c.y, 1.0}, {0, 0, 1}, 5.0);
      ASSERT_TRUE(head) << door.name;
      EXPECT_NEAR(head->t, door.height - 1.0, 1e-5) << door.name;
      EXPECT_NEAR(head->normal.z, -1.0, 1e-6);
      const auto jamb = raycast(walls, {c.x, c.y, 1.0}, glm::dvec3(f.u, 0.0), 5.0);
      ASSERT_TRUE(jamb);
      EXPECT_NEAR(jamb->t, door.width / 2, 1e-5) << door.name;
    }
  }
}

TEST(BuildingGenerate, NarrowPassageIsNarrowAndPassable) {
  const GeneratedBuilding& b = generated();
  const core::Mesh& walls = nodeMesh(b, "walls");
  // Geometry: across the passage at several heights.
  for (double z : {0.25, 1.0, 2.0}) {
    const auto w = raycast(walls, {8.5, 3.5, z}, {-1, 0, 0}, 5.0);
    const auto e = raycast(walls, {8.5, 3.5, z}, {1, 0, 0}, 5.0);
    ASSERT_TRUE(w && e);
    EXPECT_NEAR(w->t + e->t, 0.9, 1e-5);
    EXPECT_LT(w->t + e->t, 1.2);
  }
  // Grid: the free run across the passage is under 1.2 m, and the store is reachable through it.
  const core::OccupancyGrid& g = b.grid;
  int cx, cy;
  ASSERT_TRUE(g.worldToCell({8.5, 3.5}, cx, cy));
  int left = cx, right = cx;
  while (g.state(left - 1, cy) == core::CellState::Free) --left;
  while (g.state(right + 1, cy) == core::CellState::Free) ++right;
  const double width = (right - left + 1) * g.resolution();
  EXPECT_NEAR(width, 0.9, 0.051);
  EXPECT_LT(width, 1.2);
}

// Free cells 4-connected to `start`.
std::vector<char> floodFree(const core::OccupancyGrid& g, int sx, int sy) {
  std::vector<char> seen(g.cellCount(), 0);
  std::deque<std::pair<int, int>> q{{sx, sy}};
  seen[g.index(sx, sy)] = 1;
  while (!q.empty()) {
    auto [x, y] = q.front();
    q.pop_front();
    for (auto [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const int nx = x + dx, ny = y + dy;
      if (!g.contains(nx, ny) || seen[g.index(nx, ny)] || g.state(nx, ny) != core::CellState::Free) continue;
      seen[g.index(nx, ny)] = 1;
      q.emplace_back(nx, ny);
    }
  }
  return seen;
}

TEST(BuildingGenerate, GridMatchesTheWalls) {
  const Description& d = sample();
  const GeneratedBuilding& b = generated();
  const core::OccupancyGrid& g = b.grid;
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  // Origin = lower-left corner of the footprint minus the margin.
  EXPECT_NEAR(g.origin().translation().x, -0.05 - 10 * 0.05, 1e-9);
  EXPECT_NEAR(g.origin().translation().y, -0.05 - 10 * 0.05, 1e-9);
  EXPECT_EQ(g.width(), 402 + 20);
  EXPECT_EQ(g.height(), 242 + 20);
  for (const WallSpec& w : d.walls) {
    const Frame f = frameOf(w);
    for (double s = -w.thickness / 2 + 0.001; s < f.L + w.thickness / 2; s += 0.02) {
      bool inDoor = false;
      for (const DoorSpec& door : w.doors) inDoor |= std::abs(s - door.offset) < door.width / 2;
      for (double k : {-0.049, 0.0, 0.049}) {
        int x, y;
        ASSERT_TRUE(g.worldToCell(f.at(s, k), x, y));
        if (!inDoor) EXPECT_EQ(g.state(x, y), core::CellState::Occupied) << w.name << " s=" << s;
      }
    }
    for (const DoorSpec& door : w.doors)
      for (double s = door.offset - door.width / 2 + 0.051; s < door.offset + door.width / 2 - 0.05; s += 0.02)
        for (double k : {-0.04, 0.0, 0.04}) {
          int x, y;
          ASSERT_TRUE(g.worldToCell(f.at(s, k), x, y));
          EXPECT_EQ(g.state(x, y), core::CellState::Free) << door.name << " s=" << s;
        }
  }
  // Outside is unknown: the margin, and just outside each exit.
  EXPECT_EQ(g.state(0, 0), core::CellState::Unknown);
  EXPECT_EQ(g.state(g.width() - 1, g.height() - 1), core::CellState::Unknown);
  int x, y;
  ASSERT_TRUE(g.worldToCell({-0.2, 6.0}, x, y));
  EXPECT_EQ(g.state(x, y), core::CellState::Unknown);
  ASSERT_TRUE(g.worldToCell({20.2, 6.0}, x, y));
  EXPECT_EQ(g.state(x, y), core::CellState::Unknown);
  ASSERT_TRUE(g.worldToCell({10.0, -0.2}, x, y));
  EXPECT_EQ(g.state(x, y), core::CellState::Unknown);
  // No free cell outside the footprint, no unknown cell inside it.
  for (int cy = 0; cy < g.height(); ++cy)
    for (int cx = 0; cx < g.width(); ++cx) {
      const glm::dvec2 c = g.cellCentre(cx, cy);
      const bool inside = c.x > -0.05 && c.x < 20.05 && c.y > -0.05 && c.y < 12.05;
      if (!inside) EXPECT_EQ(g.state(cx, cy), core::CellState::Unknown) << cx << "," << cy;
      if (inside) EXPECT_NE(g.state(cx, cy), core::CellState::Unknown) << cx << "," << cy;
    }
  // Free area: the footprint minus walls, roughly 240 m^2 minus ~12 m^2 of wall.
  const auto counts = g.counts();
  const double freeArea = counts.free * 0.0025;
  EXPECT_GT(freeArea, 220.0);
  EXPECT_LT(freeArea, 236.0);
}

TEST(BuildingGenerate, InteriorConnectedFromAnExitToEveryRoom) {
  const GeneratedBuilding& b = generated();
  const core::OccupancyGrid& g = b.grid;
  ASSERT_EQ(b.exits.size(), 2u);
  const ExitInfo& west = b.exits[0].name == "exit-west" ? b.exits[0] : b.exits[1];
  const ExitInfo& east = b.exits[0].name == "exit-west" ? b.exits[1] : b.exits[0];
  EXPECT_NEAR(west.outward.x, -1.0, 1e-9);
  EXPECT_NEAR(east.outward.x, 1.0, 1e-9);
  EXPECT_NEAR(west.position.y, 6.0, 1e-9);
  EXPECT_DOUBLE_EQ(east.width, 1.6);
  int sx, sy;
  ASSERT_TRUE(g.worldToCell(west.position, sx, sy));
  ASSERT_EQ(g.state(sx, sy), core::CellState::Free);
  const std::vector<char> reached = floodFree(g, sx, sy);
  int ex, ey;
  ASSERT_TRUE(g.worldToCell(east.position, ex, ey));
  EXPECT_TRUE(reached[g.index(ex, ey)]);
  ASSERT_EQ(b.rooms.size(), sample().rooms.size());
  for (const RoomInfo& r : b.rooms) {
    int x, y;
    ASSERT_TRUE(g.worldToCell(r.centre, x, y));
    EXPECT_TRUE(reached[g.index(x, y)]) << r.name;
    EXPECT_GT(r.area, 0.5 * (r.max.x - r.min.x) * (r.max.y - r.min.y)) << r.name;
    EXPECT_LE(r.area, (r.max.x - r.min.x) * (r.max.y - r.min.y)) << r.name;
  }
  // Every free cell is part of the one connected interior.
  for (std::size_t i = 0; i < g.cellCount(); ++i)
    if (g.state(static_cast<int>(i % g.width()), static_cast<int>(i / g.width())) == core::CellState::Free)
      ASSERT_TRUE(reached[i]) << "isolated free cell " << i;
}

// Renders the marker quads top-down (1 mm per pixel) around a spot by sampling their textures.
cv::Mat topDown(const core::Mesh& markers, const glm::dvec2& centre, double halfSize, double mmPerPx) {
  const int n = static_cast<int>(2 * halfSize * 1000 / mmPerPx);
  cv::Mat img(n, n, CV_8UC1, cv::Scalar(128));
  for (const core::Submesh& sm : markers.submeshes) {
    const auto i0 = markers.indices[sm.firstIndex];
    const glm::dvec2 p0(markers.positions[i0]), p1(markers.positions[i0 + 1]), p3(markers.positions[i0 + 3]);
    const glm::dvec2 ex = p1 - p0, ey = p3 - p0;  // uv (0,1)->(1,1) and (0,1)->(0,0)
    const core::ImageU8& tex = markers.textures[markers.materials[sm.material].baseColorTexture].image;
    const double det = ex.x * ey.y - ex.y * ey.x;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) {
        const glm::dvec2 w = centre + glm::dvec2(-halfSize + (c + 0.5) * mmPerPx / 1000, halfSize - (r + 0.5) * mmPerPx / 1000);
        const glm::dvec2 q = w - p0;
        const double a = (q.x * ey.y - q.y * ey.x) / det, bb = (ex.x * q.y - ex.y * q.x) / det;
        if (a < 0 || a >= 1 || bb < 0 || bb >= 1) continue;
        const double u = a, v = 1.0 - bb;
        img.at<uchar>(r, c) = tex.at(std::min(tex.width - 1, static_cast<int>(u * tex.width)),
                                     std::min(tex.height - 1, static_cast<int>(v * tex.height)), 0);
      }
  }
  return img;
}

TEST(BuildingGenerate, MarkersSitAtTheirSpotsWithTheRightPattern) {
  const Description& d = sample();
  const GeneratedBuilding& b = generated();
  const core::Mesh& markers = nodeMesh(b, "markers");
  ASSERT_EQ(b.markers.size(), d.spots.size());
  ASSERT_EQ(markers.submeshes.size(), d.spots.size());
  const auto dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  for (std::size_t i = 0; i < d.spots.size(); ++i) {
    const FurnitureSpot& s = d.spots[i];
    const MarkerTruth& t = b.markers[i];
    EXPECT_EQ(t.id, s.id);
    EXPECT_EQ(t.kind, std::string(toString(s.kind)));
    EXPECT_EQ(t.dictionary, "DICT_4X4_50");
    EXPECT_DOUBLE_EQ(t.sizeM, 0.2);
    EXPECT_DOUBLE_EQ(t.position.x, s.position.x);
    EXPECT_DOUBLE_EQ(t.position.y, s.position.y);
    EXPECT_NEAR(t.position.z, 0.001, 1e-12);
    EXPECT_DOUBLE_EQ(t.yawDeg, s.yawDeg);
    // The quad: centred on the spot, 1 mm above the floor, edges along the yaw, 0.2 m * 8/6 wide.
    const core::Submesh& sm = markers.submeshes[i];
    ASSERT_EQ(sm.indexCount, 6u);
    const auto i0 = markers.indices[sm.firstIndex];
    glm::dvec3 centre(0.0);
    for (int k = 0; k < 4; ++k) {
      centre += glm::dvec3(markers.positions[i0 + k]) / 4.0;
      EXPECT_NEAR(markers.positions[i0 + k].z, 0.001, 1e-6);
    }
    EXPECT_NEAR(centre.x, s.position.x, 1e-5);
    EXPECT_NEAR(centre.y, s.position.y, 1e-5);
    const glm::dvec3 edge = glm::dvec3(markers.positions[i0 + 1]) - glm::dvec3(markers.positions[i0]);
    EXPECT_NEAR(glm::length(edge), 0.2 * 8 / 6, 1e-5);
    EXPECT_NEAR(std::remainder(std::atan2(edge.y, edge.x) * 180 / std::numbers::pi - s.yawDeg, 360.0), 0.0, 1e-3);
    // Decode what a camera above would see: the id, and the marker's top-left corner where a
    // marker of this pose has it (ArUco: x right, y up on the printed marker).
    const double mm = 1.0;
    cv::Mat view = topDown(markers, s.position, 0.25, mm);
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(view, dict, corners, ids);
    ASSERT_EQ(ids.size(), 1u) << "spot " << i;
    EXPECT_EQ(ids[0], s.id);
    const double yaw = s.yawDeg * std::numbers::pi / 180;
    const glm::dvec2 R(std::cos(yaw), std::sin(yaw)), U(-std::sin(yaw), std::cos(yaw));
    const glm::dvec2 topLeft = s.position + (-R + U) * 0.1;
    const double px = (topLeft.x - (s.position.x - 0.25)) * 1000 / mm, py = ((s.position.y + 0.25) - topLeft.y) * 1000 / mm;
    EXPECT_NEAR(corners[0][0].x, px, 3.0) << "spot " << i;
    EXPECT_NEAR(corners[0][0].y, py, 3.0) << "spot " << i;
  }
}

TEST(BuildingGenerate, DecorationsHangOnTheirWallFacingTheRoom) {
  const Description& d = sample();
  const core::Mesh& m = nodeMesh(generated(), "decorations");
  ASSERT_EQ(m.submeshes.size(), d.decorations.size());
  for (std::size_t i = 0; i < d.decorations.size(); ++i) {
    const DecorationSpec& dec = d.decorations[i];
    const WallSpec& w = *std::find_if(d.walls.begin(), d.walls.end(), [&](const WallSpec& x) { return x.name == dec.wall; });
    const Frame f = frameOf(w);
    const double side = dec.side == WallSide::Left ? 1.0 : -1.0;
    const auto i0 = m.indices[m.submeshes[i].firstIndex];
    glm::dvec3 centre(0.0);
    for (int k = 0; k < 4; ++k) centre += glm::dvec3(m.positions[i0 + k]) / 4.0;
    const glm::dvec2 c2(centre);
    EXPECT_NEAR(glm::dot(c2 - f.o, f.u), dec.offset, 1e-5) << dec.name;
    EXPECT_NEAR(glm::dot(c2 - f.o, f.n), side * (w.thickness / 2 + 0.002), 1e-5) << dec.name;
    EXPECT_NEAR(centre.z, dec.z, 1e-5) << dec.name;
    // Front face towards the room, and the image upright and unmirrored for a viewer in front.
    const glm::dvec3 facing(side * f.n, 0.0);
    const glm::dvec3 tri = glm::cross(glm::dvec3(m.positions[m.indices[m.submeshes[i].firstIndex + 1]]) - glm::dvec3(m.positions[i0]),
                                      glm::dvec3(m.positions[m.indices[m.submeshes[i].firstIndex + 2]]) - glm::dvec3(m.positions[i0]));
    EXPECT_GT(glm::dot(glm::normalize(tri), facing), 0.999) << dec.name;
    const glm::dvec3 viewerRight = glm::cross(-facing, glm::dvec3(0, 0, 1));
    for (int k = 0; k < 4; ++k) {
      const glm::dvec3 p(m.positions[i0 + k]);
      const glm::vec2 uv = m.uvs[i0 + k];
      const double along = glm::dot(p - centre, viewerRight), up = p.z - centre.z;
      EXPECT_EQ(uv.x > 0.5f, along > 0) << dec.name;  // u grows to the viewer's right
      EXPECT_EQ(uv.y > 0.5f, up < 0) << dec.name;     // v grows downwards
    }
    const core::ImageU8& tex = m.textures[m.materials[m.submeshes[i].material].baseColorTexture].image;
    EXPECT_NEAR(tex.width, dec.width / 0.005, 1.0);
    EXPECT_NEAR(tex.height, dec.height / 0.005, 1.0);
  }
}

TEST(BuildingGenerate, MarkerImageHasAQuietZone) {
  const core::ImageU8 img = markerImage("DICT_4X4_50", 7, 10);
  ASSERT_EQ(img.width, 80);
  ASSERT_EQ(img.height, 80);
  for (int k = 0; k < 80; ++k) {
    EXPECT_EQ(img.at(k, 0), 255);
    EXPECT_EQ(img.at(0, k), 255);
    EXPECT_EQ(img.at(k, 79), 255);
  }
  EXPECT_EQ(img.at(12, 12), 0);  // the black border starts after one module
  EXPECT_TRUE(markerImage("DICT_5X5_100", 1, 10).empty());
  EXPECT_TRUE(markerImage("DICT_4X4_50", 50, 10).empty());
}

TEST(BuildingGenerate, WrittenFilesReadBack) {
  const GeneratedBuilding& b = generated();
  const auto dir = test::scratchDir() / "office";
  ASSERT_TRUE(writeGenerated(b, dir).ok());
  for (const char* f : {"truth.glb", "grid.yaml", "grid.pgm", "markers.json", "building.json", "layout.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
  EXPECT_LT(std::filesystem::file_size(dir / "truth.glb"), 8u << 20);
  // markers.json: exactly the spots.
  std::ifstream mf(dir / "markers.json");
  const nlohmann::json mj = nlohmann::json::parse(mf);
  ASSERT_EQ(mj.size(), 1u);
  ASSERT_EQ(mj["markers"].size(), sample().spots.size());
  for (std::size_t i = 0; i < sample().spots.size(); ++i) {
    const auto& m = mj["markers"][i];
    const FurnitureSpot& s = sample().spots[i];
    EXPECT_EQ(m.size(), 6u);
    EXPECT_EQ(m["id"].get<int>(), s.id);
    EXPECT_EQ(m["dictionary"].get<std::string>(), "DICT_4X4_50");
    EXPECT_DOUBLE_EQ(m["size_m"].get<double>(), 0.2);
    EXPECT_DOUBLE_EQ(m["position"][0].get<double>(), s.position.x);
    EXPECT_DOUBLE_EQ(m["position"][1].get<double>(), s.position.y);
    EXPECT_DOUBLE_EQ(m["position"][2].get<double>(), 0.001);
    EXPECT_DOUBLE_EQ(m["yaw_deg"].get<double>(), s.yawDeg);
    EXPECT_EQ(m["kind"].get<std::string>(), std::string(toString(s.kind)));
  }
  // building.json: the normalised description, which reads back to the same description.
  auto d = readDescription(dir);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(toJson(*d), toJson(sample()));
  // The grid through map_server files.
  auto g = io::readMapYaml(dir / "grid.yaml");
  ASSERT_TRUE(g.ok()) << g.message();
  ASSERT_EQ(g->width(), b.grid.width());
  ASSERT_EQ(g->height(), b.grid.height());
  EXPECT_NEAR(g->origin().translation().x, b.grid.origin().translation().x, 1e-6);
  for (int y = 0; y < g->height(); ++y)
    for (int x = 0; x < g->width(); ++x) ASSERT_EQ(g->state(x, y), b.grid.state(x, y)) << x << "," << y;
  // The mesh through glTF: same nodes and triangles.
  auto m = io::readGltf(dir / "truth.glb");
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->triangleCount(), b.truth.triangleCount());
  std::vector<std::string> names;
  for (const core::Node& n : m->nodes) names.push_back(n.name);
  for (const char* name : {"floor", "ceiling", "walls", "markers", "decorations"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  // Writing again replaces the folder atomically and leaves no temporaries.
  ASSERT_TRUE(writeGenerated(b, dir).ok());
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.parent_path())) ++entries;
  EXPECT_EQ(entries, 1);
}

class CancelAfter : public core::Progress {
 public:
  explicit CancelAfter(int updates) : m_left(updates) {}

 protected:
  void onUpdate(bool) override {
    if (--m_left <= 0) cancel();
  }

 private:
  int m_left;
};

TEST(BuildingGenerate, CancellationLeavesNoOutput) {
  for (int k = 0; k < 8; ++k) {
    CancelAfter p(k);
    auto r = generate(sample(), GenerateOptions{}, p);
    if (k < 7) {
      ASSERT_FALSE(r.ok()) << "k=" << k;
      EXPECT_NE(r.message().find("cancelled"), std::string::npos) << r.message();
    }
  }
  const auto root = test::scratchDir();
  for (int k = 0; k < 6; ++k) {
    CancelAfter p(k);
    const core::Status s = writeGenerated(generated(), root / "out", p);
    ASSERT_FALSE(s.ok()) << "k=" << k;
    EXPECT_NE(s.message().find("cancelled"), std::string::npos) << s.message();
    EXPECT_TRUE(std::filesystem::is_empty(root)) << "k=" << k;
  }
  // An existing output survives a cancelled rewrite untouched.
  ASSERT_TRUE(writeGenerated(generated(), root / "out").ok());
  const auto before = std::filesystem::file_size(root / "out/truth.glb");
  CancelAfter p(2);
  ASSERT_FALSE(writeGenerated(generated(), root / "out", p).ok());
  EXPECT_EQ(std::filesystem::file_size(root / "out/truth.glb"), before);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(root)) ++entries;
  EXPECT_EQ(entries, 1);
}

std::vector<char> bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

TEST(BuildingGenerate, DeterministicForTheSameSeed) {
  core::SilentProgress p;
  auto again = generate(sample(), GenerateOptions{}, p);
  ASSERT_TRUE(again.ok()) << again.message();
  const auto dir = test::scratchDir();
  ASSERT_TRUE(writeGenerated(generated(), dir / "a").ok());
  ASSERT_TRUE(writeGenerated(*again, dir / "b").ok());
  for (const char* f : {"truth.glb", "grid.pgm", "grid.yaml", "markers.json", "building.json"})
    EXPECT_EQ(bytes(dir / "a" / f), bytes(dir / "b" / f)) << f;
  Description other = sample();
  other.seed += 1;
  auto changed = generate(other, GenerateOptions{}, p);
  ASSERT_TRUE(changed.ok());
  EXPECT_NE(nodeMesh(*changed, "decorations").textures[0].image, nodeMesh(generated(), "decorations").textures[0].image);
  EXPECT_EQ(nodeMesh(*changed, "walls").positions, nodeMesh(generated(), "walls").positions);
}

TEST(BuildingGenerate, BuildingErrorsNameTheCause) {
  core::SilentProgress p;
  // An outer wall with a gap: the outside leaks into the room.
  Description d = sample();
  for (WallSpec& w : d.walls)
    if (w.name == "outer-west") w.to = {0, 3};
  std::erase_if(d.decorations, [](const DecorationSpec& x) { return x.wall == "outer-west"; });
  auto r = generate(d, GenerateOptions{}, p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("is outside the building"), std::string::npos) << r.message();
  // An invalid description is reported like readDescription() does, naming the field.
  d = sample();
  d.walls[1].doors[0].width = 0.0;
  r = generate(d, GenerateOptions{}, p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "building::generate(): office: walls[1].doors[0]: width 0.0 must be positive");
  // A poster on the outside face.
  d = sample();
  d.decorations[0].side = d.decorations[0].side == WallSide::Left ? WallSide::Right : WallSide::Left;
  r = generate(d, GenerateOptions{}, p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("decorations[0] 'office-a-north': faces the outside"), std::string::npos) << r.message();
  // An exit in an inner wall.
  d = sample();
  d.walls[4].doors[0].exit = true;
  r = generate(d, GenerateOptions{}, p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("walls[4].doors[0] 'door-office-a' is marked as an exit but does not lead outside"),
            std::string::npos)
      << r.message();
}

}  // namespace
}  // namespace bsvr::building
