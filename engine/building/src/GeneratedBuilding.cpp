#include "bsvr/building/GeneratedBuilding.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numbers>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>

#include "Footprint.h"
#include "MeshBuilder.h"
#include "Random.h"
#include "Textures.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"

namespace bsvr::building {
namespace {

constexpr double kMarkerLift = 0.001;      // markers float 1 mm above the floor (no z-fighting)
constexpr double kDecorationGap = 0.002;   // posters 2 mm in front of the wall face
constexpr double kPaintTexWidth = 2.56;    // metres per horizontal repeat of a wall paint
constexpr double kFloorTexWidth = 5.0;     // metres per repeat of the floor texture
constexpr double kFloorTile = 0.5;
constexpr double kCeilingTexWidth = 6.0;
constexpr double kCeilingTile = 0.6;
constexpr double kBaseboard = 0.08;
constexpr float kOccupiedLogOdds = 10.0f;
constexpr float kFreeLogOdds = -10.0f;

struct Opening {
  double a = 0, b = 0, h = 0;
};

std::vector<Opening> openingsOf(const WallSpec& w) {
  std::vector<Opening> out;
  for (const DoorSpec& d : w.doors) out.push_back({d.offset - d.width / 2, d.offset + d.width / 2, d.height});
  std::sort(out.begin(), out.end(), [](const Opening& x, const Opening& y) { return x.a < y.a; });
  return out;
}

glm::dvec3 up3(const glm::dvec2& v) { return {v.x, v.y, 0.0}; }

core::Texture texture(std::string name, core::ImageU8 image) { return core::Texture{std::move(name), std::move(image)}; }

core::Material material(std::string name, int texture, float roughness) {
  core::Material m;
  m.name = std::move(name);
  m.baseColorTexture = texture;
  m.roughness = roughness;
  return m;
}

void addWall(core::Mesh& mesh, const Description& d, std::size_t index, const UvMapping& uv) {
  const WallSpec& w = d.walls[index];
  const WallFrame f = wallFrame(w);
  const double t = w.thickness, ht = t / 2, H = w.height;
  const double s0 = -ht, s1 = f.length + ht;
  const glm::dvec3 U = up3(f.axis), N = up3(f.normal), Z(0, 0, 1);
  auto P = [&](double s, double n, double z) { return glm::dvec3(f.at(s, n), z); };
  auto sides = [&](double lo, double hi, double zlo, double zhi) {
    if (hi - lo <= 0 || zhi - zlo <= 0) return;
    addRect(mesh, P(hi, ht, zlo), -U, Z, hi - lo, zhi - zlo, uv);   // left face (+n)
    addRect(mesh, P(lo, -ht, zlo), U, Z, hi - lo, zhi - zlo, uv);   // right face (-n)
  };
  auto underside = [&](double lo, double hi, double z) {
    if (hi - lo > 0) addRect(mesh, P(lo, ht, z), U, -N, hi - lo, t, uv);
  };
  double s = s0;
  for (const Opening& o : openingsOf(w)) {
    sides(s, o.a, 0.0, H);
    underside(s, o.a, 0.0);
    addRect(mesh, P(o.a, -ht, 0.0), N, Z, t, o.h, uv);   // jamb facing +u
    addRect(mesh, P(o.b, ht, 0.0), -N, Z, t, o.h, uv);   // jamb facing -u
    if (o.h < H) {
      sides(o.a, o.b, o.h, H);   // lintel faces
      underside(o.a, o.b, o.h);  // door head
    }
    s = o.b;
  }
  sides(s, s1, 0.0, H);
  underside(s, s1, 0.0);
  addRect(mesh, P(s0, -ht, H), U, N, s1 - s0, t, uv);  // top
  if (!endBuried(d, index, false)) addRect(mesh, P(s0, ht, 0.0), -N, Z, t, H, uv);
  if (!endBuried(d, index, true)) addRect(mesh, P(s1, -ht, 0.0), N, Z, t, H, uv);
}

void footprintBounds(const Description& d, glm::dvec2& lo, glm::dvec2& hi) {
  lo = glm::dvec2(std::numeric_limits<double>::max());
  hi = -lo;
  for (const WallSpec& w : d.walls) {
    glm::dvec2 c[4];
    wallRect(w).corners(c);
    for (const glm::dvec2& p : c) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
}

// Rasterises the walls at laser height: occupied where a solid cuts the plane, unknown where the
// outside reaches (flood fill from the border with every door opening closed), free elsewhere.
core::OccupancyGrid rasterise(const Description& d, const GenerateOptions& opt, const glm::dvec2& lo, const glm::dvec2& hi) {
  const double res = opt.gridResolution;
  const int m = opt.gridMarginCells;
  const int width = static_cast<int>(std::ceil((hi.x - lo.x) / res - 1e-9)) + 2 * m;
  const int height = static_cast<int>(std::ceil((hi.y - lo.y) / res - 1e-9)) + 2 * m;
  core::OccupancyGrid grid(width, height, res, core::Pose::fromXYYaw(lo.x - m * res, lo.y - m * res, 0.0));
  enum : std::uint8_t { kOpen = 0, kWall = 1, kDoor = 2, kOutside = 3 };
  std::vector<std::uint8_t> cell(grid.cellCount(), kOpen);
  const glm::dvec2 origin(lo.x - m * res, lo.y - m * res);

  auto paint = [&](const OrientedRect& r, std::uint8_t value) {
    glm::dvec2 c[4];
    r.corners(c);
    glm::dvec2 bl = c[0], tr = c[0];
    for (const auto& p : c) {
      bl = glm::min(bl, p);
      tr = glm::max(tr, p);
    }
    const int x0 = std::max(0, static_cast<int>(std::floor((bl.x - origin.x) / res)) - 1);
    const int y0 = std::max(0, static_cast<int>(std::floor((bl.y - origin.y) / res)) - 1);
    const int x1 = std::min(width - 1, static_cast<int>(std::floor((tr.x - origin.x) / res)) + 1);
    const int y1 = std::min(height - 1, static_cast<int>(std::floor((tr.y - origin.y) / res)) + 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        OrientedRect cr;
        cr.centre = origin + glm::dvec2((x + 0.5) * res, (y + 0.5) * res);
        cr.halfLength = cr.halfWidth = res / 2;
        std::uint8_t& v = cell[grid.index(x, y)];
        if (overlaps(cr, r) && v != kWall) v = value;
      }
  };
  for (const WallSpec& w : d.walls) {
    if (w.height <= opt.laserHeight) continue;  // a low wall does not cut the plane
    double s = -w.thickness / 2;
    for (const Opening& o : openingsOf(w)) {
      if (o.h <= opt.laserHeight) continue;  // the opening is above the plane: still wall at laser height
      paint(wallPieceRect(w, s, o.a), kWall);
      s = o.b;
    }
    paint(wallPieceRect(w, s, w.length() + w.thickness / 2), kWall);
  }
  for (const WallSpec& w : d.walls)
    for (const Opening& o : openingsOf(w))
      if (o.h > opt.laserHeight) paint(wallPieceRect(w, o.a, o.b), kDoor);

  std::deque<std::pair<int, int>> queue;
  auto push = [&](int x, int y) {
    if (!grid.contains(x, y)) return;
    std::uint8_t& v = cell[grid.index(x, y)];
    if (v != kOpen) return;
    v = kOutside;
    queue.emplace_back(x, y);
  };
  for (int x = 0; x < width; ++x) push(x, 0), push(x, height - 1);
  for (int y = 0; y < height; ++y) push(0, y), push(width - 1, y);
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    push(x + 1, y), push(x - 1, y), push(x, y + 1), push(x, y - 1);
  }
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::uint8_t v = cell[grid.index(x, y)];
      grid.setLogOdds(x, y, v == kWall ? kOccupiedLogOdds : v == kOutside ? 0.0f : kFreeLogOdds);
    }
  return grid;
}

core::CellState stateAt(const core::OccupancyGrid& g, const glm::dvec2& p) {
  int x = 0, y = 0;
  if (!g.worldToCell(p, x, y)) return core::CellState::Unknown;
  return g.state(x, y);
}

std::string fmtPt(const glm::dvec2& p) { return fmt::format("[{:g}, {:g}]", p.x, p.y); }

}  // namespace

int markerModules(const std::string& dictionary) { return dictionary == "DICT_4X4_50" ? 6 : 0; }

core::ImageU8 markerImage(const std::string& dictionary, int id, int modulePixels) {
  return arucoImage(dictionary, id, modulePixels);
}

std::string markersJson(const std::vector<MarkerTruth>& markers) {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const MarkerTruth& m : markers) {
    nlohmann::ordered_json j;
    j["id"] = m.id;
    j["dictionary"] = m.dictionary;
    j["size_m"] = m.sizeM;
    j["position"] = {m.position.x, m.position.y, m.position.z};
    j["yaw_deg"] = m.yawDeg;
    j["kind"] = m.kind;
    arr.push_back(std::move(j));
  }
  nlohmann::ordered_json root;
  root["markers"] = std::move(arr);
  return root.dump(2) + "\n";
}

core::Result<GeneratedBuilding> generate(const Description& d, const GenerateOptions& opt, core::Progress& progress) {
  const std::string src = d.name.empty() ? std::string("building") : d.name;
  if (const std::string problem = descriptionProblem(d); !problem.empty())
    return core::fail("building::generate(): {}: {}", src, problem);
  if (!(opt.gridResolution > 0) || !(opt.texelSize > 0) || !(opt.posterTexelSize > 0) || opt.markerModulePixels <= 0 ||
      opt.gridMarginCells < 0)
    return core::fail("building::generate(): {}: options: resolution, texel sizes and marker pixels must be positive",
                      src);
  auto cancelled = [&]() { return progress.cancelled(); };
  const auto cancelError = [&] { return core::fail("building::generate(): {}: cancelled", src); };
  progress.begin("building: generate", 7);

  GeneratedBuilding out;
  out.description = d;
  glm::dvec2 lo, hi;
  footprintBounds(d, lo, hi);
  double top = d.wallHeight;
  for (const WallSpec& w : d.walls) top = std::max(top, w.height);
  out.boundsMin = {lo.x, lo.y, 0.0};
  out.boundsMax = {hi.x, hi.y, top};
  const double texel = opt.texelSize;

  // Floor and ceiling: one quad each over the footprint.
  {
    core::Mesh floor;
    floor.name = "floor";
    const int px = static_cast<int>(std::lround(kFloorTexWidth / texel));
    floor.textures.push_back(texture("floor_" + d.floor, floorTexture(d.floor, Random::derive(d.seed, "floor"), px,
                                                                      kFloorTile / texel)));
    floor.materials.push_back(material("floor_" + d.floor, 0, 0.7f));
    beginSubmesh(floor, 0);
    addRect(floor, {lo.x, lo.y, 0.0}, {1, 0, 0}, {0, 1, 0}, hi.x - lo.x, hi.y - lo.y,
            UvMapping{{kFloorTexWidth, kFloorTexWidth}, 0.0, false});
    finishSubmeshes(floor);
    out.truth.addMeshNode(std::move(floor), "floor");
  }
  progress.step();
  if (cancelled()) return cancelError();
  {
    core::Mesh ceiling;
    ceiling.name = "ceiling";
    const int px = static_cast<int>(std::lround(kCeilingTexWidth / texel));
    ceiling.textures.push_back(texture("ceiling", ceilingTexture(Random::derive(d.seed, "ceiling"), px, kCeilingTile / texel)));
    ceiling.materials.push_back(material("ceiling", 0, 0.9f));
    beginSubmesh(ceiling, 0);
    addRect(ceiling, {lo.x, hi.y, d.wallHeight}, {1, 0, 0}, {0, -1, 0}, hi.x - lo.x, hi.y - lo.y,
            UvMapping{{kCeilingTexWidth, kCeilingTexWidth}, 0.0, false});
    finishSubmeshes(ceiling);
    out.truth.addMeshNode(std::move(ceiling), "ceiling");
  }
  progress.step();
  if (cancelled()) return cancelError();

  // Walls: one material per paint in use, walls grouped by paint.
  {
    core::Mesh walls;
    walls.name = "walls";
    const int texW = static_cast<int>(std::lround(kPaintTexWidth / texel));
    const int texH = static_cast<int>(std::lround(d.wallHeight / texel));
    const UvMapping uv{{kPaintTexWidth, d.wallHeight}, d.wallHeight, false};
    for (const std::string& paint : paintNames()) {
      bool used = false;
      for (std::size_t i = 0; i < d.walls.size(); ++i) {
        if (d.walls[i].paint != paint) continue;
        if (!used) {
          walls.textures.push_back(texture("wall_" + paint, paintTexture(paint, Random::derive(d.seed, "paint", walls.textures.size()),
                                                                         texW, texH,
                                                                         static_cast<int>(std::lround(kBaseboard / texel)))));
          walls.materials.push_back(material("wall_" + paint, static_cast<int>(walls.textures.size()) - 1, 0.9f));
          beginSubmesh(walls, static_cast<int>(walls.materials.size()) - 1);
          used = true;
        }
        addWall(walls, d, i, uv);
      }
    }
    finishSubmeshes(walls);
    out.truth.addMeshNode(std::move(walls), "walls");
  }
  progress.step();
  if (cancelled()) return cancelError();

  // Markers: printed squares with their white quiet zone, flat on the floor.
  {
    core::Mesh markers;
    markers.name = "markers";
    const double side = markerQuadSide(d);
    for (const FurnitureSpot& s : d.spots) {
      core::ImageU8 grey = arucoImage(d.markerDictionary, s.id, opt.markerModulePixels);
      core::ImageU8 rgb(grey.width, grey.height, 3);
      for (std::size_t p = 0; p < grey.pixelCount(); ++p)
        for (int c = 0; c < 3; ++c) rgb.data[p * 3 + c] = grey.data[p];
      markers.textures.push_back(texture(fmt::format("aruco_{}_{}", d.markerDictionary, s.id), std::move(rgb)));
      markers.materials.push_back(material(fmt::format("marker_{}", s.id), static_cast<int>(markers.textures.size()) - 1, 0.8f));
      beginSubmesh(markers, static_cast<int>(markers.materials.size()) - 1);
      const double yaw = s.yawDeg * std::numbers::pi / 180.0;
      const glm::dvec3 R(std::cos(yaw), std::sin(yaw), 0), U(-std::sin(yaw), std::cos(yaw), 0);
      const glm::dvec3 centre(s.position, kMarkerLift);
      addRect(markers, centre - R * (side / 2) - U * (side / 2), R, U, side, side, UvMapping{{1, 1}, 0, true});
      MarkerTruth t;
      t.id = s.id;
      t.dictionary = d.markerDictionary;
      t.sizeM = d.markerSize;
      t.position = centre;
      t.yawDeg = s.yawDeg;
      t.kind = std::string(toString(s.kind));
      out.markers.push_back(std::move(t));
    }
    finishSubmeshes(markers);
    if (!markers.positions.empty()) out.truth.addMeshNode(std::move(markers), "markers", glm::mat4(1.0f), markersJson(out.markers));
  }
  progress.step();
  if (cancelled()) return cancelError();

  // Decorations: posters just in front of their wall face, each with its own texture.
  {
    core::Mesh decorations;
    decorations.name = "decorations";
    for (std::size_t i = 0; i < d.decorations.size(); ++i) {
      const DecorationSpec& dec = d.decorations[i];
      const auto wit = std::find_if(d.walls.begin(), d.walls.end(), [&](const WallSpec& w) { return w.name == dec.wall; });
      const WallSpec& w = *wit;
      const WallFrame f = wallFrame(w);
      const int px = std::max(8, static_cast<int>(std::lround(dec.width / opt.posterTexelSize)));
      const int py = std::max(8, static_cast<int>(std::lround(dec.height / opt.posterTexelSize)));
      decorations.textures.push_back(texture(fmt::format("decoration_{}", dec.name),
                                             decorationTexture(dec.style, Random::derive(d.seed, "decoration", i), px, py)));
      decorations.materials.push_back(material(fmt::format("decoration_{}", dec.name), static_cast<int>(i), 0.6f));
      beginSubmesh(decorations, static_cast<int>(i));
      const double n = (w.thickness / 2 + kDecorationGap) * (dec.side == WallSide::Left ? 1.0 : -1.0);
      const double a = dec.offset - dec.width / 2, b = dec.offset + dec.width / 2, zlo = dec.z - dec.height / 2;
      const glm::dvec3 U = up3(f.axis);
      if (dec.side == WallSide::Left)
        addRect(decorations, glm::dvec3(f.at(b, n), zlo), -U, {0, 0, 1}, dec.width, dec.height, UvMapping{{1, 1}, 0, true});
      else
        addRect(decorations, glm::dvec3(f.at(a, n), zlo), U, {0, 0, 1}, dec.width, dec.height, UvMapping{{1, 1}, 0, true});
    }
    finishSubmeshes(decorations);
    if (!decorations.positions.empty()) out.truth.addMeshNode(std::move(decorations), "decorations");
  }
  progress.step();
  if (cancelled()) return cancelError();

  out.grid = rasterise(d, opt, lo, hi);
  progress.step();
  if (cancelled()) return cancelError();

  // Checks that need the grid: closed outline, exits that lead out, posters inside.
  const double probe = opt.gridResolution * 2;
  for (std::size_t i = 0; i < d.rooms.size(); ++i) {
    const RoomSpec& r = d.rooms[i];
    RoomInfo info{r.name, r.kind, r.min, r.max, (r.min + r.max) * 0.5, 0.0};
    int cx = 0, cy = 0;
    if (!out.grid.worldToCell(info.centre, cx, cy) || out.grid.state(cx, cy) == core::CellState::Unknown)
      return core::fail("building::generate(): {}: rooms[{}] '{}': its centre {} is outside the building (do the outer "
                        "walls close? only door openings may interrupt them)",
                        src, i, r.name, fmtPt(info.centre));
    if (out.grid.state(cx, cy) == core::CellState::Occupied)
      return core::fail("building::generate(): {}: rooms[{}] '{}': its centre {} lies inside a wall", src, i, r.name,
                        fmtPt(info.centre));
    // Clear floor area: free cells of the room rectangle connected to its centre.
    std::vector<char> seen(out.grid.cellCount(), 0);
    std::deque<std::pair<int, int>> q{{cx, cy}};
    seen[out.grid.index(cx, cy)] = 1;
    std::size_t count = 0;
    while (!q.empty()) {
      const auto [x, y] = q.front();
      q.pop_front();
      ++count;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (!out.grid.contains(nx, ny) || seen[out.grid.index(nx, ny)]) continue;
        const glm::dvec2 c = out.grid.cellCentre(nx, ny);
        if (c.x < r.min.x || c.x > r.max.x || c.y < r.min.y || c.y > r.max.y) continue;
        if (out.grid.state(nx, ny) != core::CellState::Free) continue;
        seen[out.grid.index(nx, ny)] = 1;
        q.emplace_back(nx, ny);
      }
    }
    info.area = static_cast<double>(count) * opt.gridResolution * opt.gridResolution;
    out.rooms.push_back(std::move(info));
  }
  for (std::size_t i = 0; i < d.walls.size(); ++i) {
    const WallSpec& w = d.walls[i];
    const WallFrame f = wallFrame(w);
    for (std::size_t k = 0; k < w.doors.size(); ++k) {
      const DoorSpec& door = w.doors[k];
      if (!door.exit) continue;
      const double reach = w.thickness / 2 + probe;
      const bool leftOut = stateAt(out.grid, f.at(door.offset, reach)) == core::CellState::Unknown;
      const bool rightOut = stateAt(out.grid, f.at(door.offset, -reach)) == core::CellState::Unknown;
      if (leftOut == rightOut)
        return core::fail("building::generate(): {}: walls[{}].doors[{}] '{}' is marked as an exit but {}", src, i, k,
                          door.name, leftOut ? "both sides are outside" : "does not lead outside");
      ExitInfo e;
      e.name = door.name;
      e.wall = w.name;
      e.position = f.at(door.offset, 0.0);
      e.outward = leftOut ? f.normal : -f.normal;
      e.width = door.width;
      e.height = door.height;
      out.exits.push_back(std::move(e));
    }
  }
  for (std::size_t i = 0; i < d.decorations.size(); ++i) {
    const DecorationSpec& dec = d.decorations[i];
    const WallSpec& w = *std::find_if(d.walls.begin(), d.walls.end(), [&](const WallSpec& x) { return x.name == dec.wall; });
    const WallFrame f = wallFrame(w);
    const double n = (w.thickness / 2 + probe) * (dec.side == WallSide::Left ? 1.0 : -1.0);
    if (stateAt(out.grid, f.at(dec.offset, n)) == core::CellState::Unknown)
      return core::fail("building::generate(): {}: decorations[{}] '{}': faces the outside of the building (side '{}' "
                        "of wall '{}'; use the other side)",
                        src, i, dec.name, dec.side == WallSide::Left ? "left" : "right", w.name);
  }
  for (std::size_t i = 0; i < d.spots.size(); ++i)
    if (stateAt(out.grid, d.spots[i].position) != core::CellState::Free)
      return core::fail("building::generate(): {}: furniture[{}]: marker {} at {} is not on the free floor inside the "
                        "building",
                        src, i, d.spots[i].id, fmtPt(d.spots[i].position));
  progress.step();
  progress.end();
  if (cancelled()) return cancelError();
  if (core::Status s = out.truth.validate(); !s) return core::fail("building::generate(): {}: {}", src, s.message());
  return out;
}

namespace {

core::Status writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return core::fail("building::writeGenerated(): {}: cannot create the file", path.string());
  f << text;
  f.flush();
  if (!f) return core::fail("building::writeGenerated(): {}: write error", path.string());
  return {};
}

std::string layoutJson(const GeneratedBuilding& b) {
  using oj = nlohmann::ordered_json;
  oj rooms = oj::array(), exits = oj::array();
  for (const RoomInfo& r : b.rooms)
    rooms.push_back({{"name", r.name}, {"kind", r.kind}, {"min", {r.min.x, r.min.y}}, {"max", {r.max.x, r.max.y}},
                     {"centre", {r.centre.x, r.centre.y}}, {"free_area_m2", r.area}});
  for (const ExitInfo& e : b.exits)
    exits.push_back({{"name", e.name}, {"wall", e.wall}, {"position", {e.position.x, e.position.y}},
                     {"outward", {e.outward.x, e.outward.y}}, {"width", e.width}, {"height", e.height}});
  oj root;
  root["bounds_min"] = {b.boundsMin.x, b.boundsMin.y, b.boundsMin.z};
  root["bounds_max"] = {b.boundsMax.x, b.boundsMax.y, b.boundsMax.z};
  root["rooms"] = std::move(rooms);
  root["exits"] = std::move(exits);
  return root.dump(2) + "\n";
}

}  // namespace

core::Status writeGenerated(const GeneratedBuilding& building, const std::filesystem::path& outDir) {
  core::SilentProgress progress;
  return writeGenerated(building, outDir, progress);
}

core::Status writeGenerated(const GeneratedBuilding& b, const std::filesystem::path& outDir, core::Progress& progress) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  std::error_code ec;
  const fs::path target = fs::absolute(outDir, ec).lexically_normal();
  fs::path parent = target.parent_path();
  fs::path name = target.filename();
  if (name.empty()) {  // "out/" -> "out"
    name = parent.filename();
    parent = parent.parent_path();
  }
  const fs::path dest = parent / name;
  fs::create_directories(parent, ec);
  if (ec) return core::fail("building::writeGenerated(): {}: cannot create the parent folder: {}", dest.string(), ec.message());
  const std::string tag = fmt::format("{}-{}", std::chrono::steady_clock::now().time_since_epoch().count(), counter++);
  const fs::path tmp = parent / fmt::format(".{}.tmp-{}", name.string(), tag);
  fs::create_directory(tmp, ec);
  if (ec) return core::fail("building::writeGenerated(): {}: cannot create {}: {}", dest.string(), tmp.string(), ec.message());
  auto abandon = [&](core::Error e) -> core::Status {
    std::error_code rc;
    fs::remove_all(tmp, rc);
    return e;
  };
  const auto cancelled = [&] { return core::fail("building::writeGenerated(): {}: cancelled", dest.string()); };

  progress.begin("building: write", 5);
  if (progress.cancelled()) return abandon(cancelled());
  if (core::Status s = io::writeGltf(b.truth, tmp / "truth.glb"); !s) return abandon(s.error());
  progress.step();
  if (progress.cancelled()) return abandon(cancelled());
  if (core::Status s = io::writeMapYaml(b.grid, tmp / "grid.yaml"); !s) return abandon(s.error());
  progress.step();
  if (progress.cancelled()) return abandon(cancelled());
  if (core::Status s = writeText(tmp / "markers.json", markersJson(b.markers)); !s) return abandon(s.error());
  if (core::Status s = writeText(tmp / "layout.json", layoutJson(b)); !s) return abandon(s.error());
  progress.step();
  if (progress.cancelled()) return abandon(cancelled());
  if (core::Status s = writeText(tmp / "building.json", toJson(b.description)); !s) return abandon(s.error());
  progress.step();
  if (progress.cancelled()) return abandon(cancelled());

  // Swap the finished folder in; an old output is moved aside first and removed afterwards.
  fs::path old;
  if (fs::exists(dest, ec)) {
    old = parent / fmt::format(".{}.old-{}", name.string(), tag);
    fs::rename(dest, old, ec);
    if (ec) return abandon(core::fail("building::writeGenerated(): {}: cannot move the old output aside: {}", dest.string(), ec.message()));
  }
  fs::rename(tmp, dest, ec);
  if (ec) {
    std::error_code rc;
    if (!old.empty()) fs::rename(old, dest, rc);
    return abandon(core::fail("building::writeGenerated(): {}: cannot rename the temporary folder: {}", dest.string(), ec.message()));
  }
  if (!old.empty()) fs::remove_all(old, ec);
  progress.step();
  progress.end();
  return {};
}

}  // namespace bsvr::building
