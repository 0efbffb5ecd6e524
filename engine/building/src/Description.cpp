#include "bsvr/building/Description.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "Footprint.h"

namespace bsvr::building {
namespace {

using nlohmann::json;

// Thrown only inside this file and turned into core::Error at the API boundary.
struct DescriptionError {
  std::string message;
};

[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw DescriptionError{path.empty() ? what : fmt::format("{}: {}", path, what)};
}

std::string jsonTypeName(const json& j) { return j.type_name(); }

void checkKeys(const json& obj, const std::string& path, std::initializer_list<const char*> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    const bool known = std::any_of(allowed.begin(), allowed.end(), [&](const char* k) { return it.key() == k; });
    if (!known) {
      std::string list;
      for (const char* k : allowed) list += (list.empty() ? "" : ", ") + std::string(k);
      bad(path, fmt::format("unknown field '{}' (expected one of: {})", it.key(), list));
    }
  }
}

const json& member(const json& obj, const std::string& path, const char* key) {
  auto it = obj.find(key);
  if (it == obj.end()) bad(path, fmt::format("missing field '{}'", key));
  return *it;
}

std::string sub(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

double number(const json& obj, const std::string& path, const char* key, const double* fallback = nullptr) {
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (fallback) return *fallback;
    bad(path, fmt::format("missing field '{}'", key));
  }
  if (!it->is_number()) bad(sub(path, key), fmt::format("must be a number, not {}", jsonTypeName(*it)));
  const double v = it->get<double>();
  if (!std::isfinite(v)) bad(sub(path, key), "must be finite");
  return v;
}

double numberOr(const json& obj, const std::string& path, const char* key, double fallback) {
  return number(obj, path, key, &fallback);
}

std::string string(const json& obj, const std::string& path, const char* key, const std::string* fallback = nullptr) {
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (fallback) return *fallback;
    bad(path, fmt::format("missing field '{}'", key));
  }
  if (!it->is_string()) bad(sub(path, key), fmt::format("must be a string, not {}", jsonTypeName(*it)));
  return it->get<std::string>();
}

std::string stringOr(const json& obj, const std::string& path, const char* key, const std::string& fallback) {
  return string(obj, path, key, &fallback);
}

glm::dvec2 point(const json& obj, const std::string& path, const char* key) {
  const json& j = member(obj, path, key);
  const std::string p = sub(path, key);
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    bad(p, fmt::format("must be an array of two numbers [x, y], not {}", j.dump()));
  const glm::dvec2 v(j[0].get<double>(), j[1].get<double>());
  if (!std::isfinite(v.x) || !std::isfinite(v.y)) bad(p, "must be finite");
  return v;
}

const json& array(const json& obj, const std::string& path, const char* key, bool required) {
  static const json empty = json::array();
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) bad(path, fmt::format("missing field '{}'", key));
    return empty;
  }
  if (!it->is_array()) bad(sub(path, key), fmt::format("must be an array, not {}", jsonTypeName(*it)));
  return *it;
}

void requireObject(const json& j, const std::string& path) {
  if (!j.is_object()) bad(path, fmt::format("must be an object, not {}", jsonTypeName(j)));
}

std::string indexed(const char* key, std::size_t i) { return fmt::format("{}[{}]", key, i); }

bool oneOf(const std::vector<std::string>& list, const std::string& v) {
  return std::find(list.begin(), list.end(), v) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const auto& v : list) s += (s.empty() ? "" : ", ") + v;
  return s;
}

Description parse(const json& root) {
  requireObject(root, "");
  checkKeys(root, "", {"version", "name", "units", "seed", "wall_height", "wall_thickness", "floor", "markers",
                       "walls", "rooms", "furniture", "decorations"});
  Description d;
  {
    const json& v = member(root, "", "version");
    if (!v.is_number_integer()) bad("version", fmt::format("must be an integer, not {}", v.dump()));
    d.version = v.get<int>();
    if (d.version != kDescriptionVersion)
      bad("version", fmt::format("{} is not supported (this build reads version {})", d.version, kDescriptionVersion));
  }
  d.name = stringOr(root, "", "name", "building");
  if (const std::string units = stringOr(root, "", "units", "m"); units != "m")
    bad("units", fmt::format("'{}' is not supported (only metres, \"m\")", units));
  if (auto it = root.find("seed"); it != root.end()) {
    if (!it->is_number_unsigned()) bad("seed", fmt::format("must be a non-negative integer, not {}", it->dump()));
    d.seed = it->get<std::uint64_t>();
  }
  d.wallHeight = numberOr(root, "", "wall_height", d.wallHeight);
  d.wallThickness = numberOr(root, "", "wall_thickness", d.wallThickness);
  d.floor = stringOr(root, "", "floor", d.floor);
  if (auto it = root.find("markers"); it != root.end()) {
    requireObject(*it, "markers");
    checkKeys(*it, "markers", {"dictionary", "size_m"});
    d.markerDictionary = stringOr(*it, "markers", "dictionary", d.markerDictionary);
    d.markerSize = numberOr(*it, "markers", "size_m", d.markerSize);
  }

  const json& walls = array(root, "", "walls", true);
  for (std::size_t i = 0; i < walls.size(); ++i) {
    const std::string p = indexed("walls", i);
    const json& w = walls[i];
    requireObject(w, p);
    checkKeys(w, p, {"name", "from", "to", "thickness", "height", "paint", "doors"});
    WallSpec wall;
    wall.name = string(w, p, "name");
    wall.from = point(w, p, "from");
    wall.to = point(w, p, "to");
    wall.thickness = numberOr(w, p, "thickness", d.wallThickness);
    wall.height = numberOr(w, p, "height", d.wallHeight);
    wall.paint = stringOr(w, p, "paint", wall.paint);
    const json& doors = array(w, p, "doors", false);
    for (std::size_t k = 0; k < doors.size(); ++k) {
      const std::string dp = p + "." + indexed("doors", k);
      const json& dj = doors[k];
      requireObject(dj, dp);
      checkKeys(dj, dp, {"name", "offset", "width", "height", "exit"});
      DoorSpec door;
      door.name = stringOr(dj, dp, "name", fmt::format("{}-door{}", wall.name, k));
      door.offset = number(dj, dp, "offset");
      door.width = number(dj, dp, "width");
      door.height = numberOr(dj, dp, "height", door.height);
      if (auto it = dj.find("exit"); it != dj.end()) {
        if (!it->is_boolean()) bad(dp + ".exit", fmt::format("must be true or false, not {}", it->dump()));
        door.exit = it->get<bool>();
      }
      wall.doors.push_back(std::move(door));
    }
    d.walls.push_back(std::move(wall));
  }

  const json& rooms = array(root, "", "rooms", false);
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    const std::string p = indexed("rooms", i);
    requireObject(rooms[i], p);
    checkKeys(rooms[i], p, {"name", "kind", "min", "max"});
    RoomSpec r;
    r.name = string(rooms[i], p, "name");
    r.kind = stringOr(rooms[i], p, "kind", "room");
    r.min = point(rooms[i], p, "min");
    r.max = point(rooms[i], p, "max");
    d.rooms.push_back(std::move(r));
  }

  const json& spots = array(root, "", "furniture", false);
  for (std::size_t i = 0; i < spots.size(); ++i) {
    const std::string p = indexed("furniture", i);
    const json& s = spots[i];
    requireObject(s, p);
    checkKeys(s, p, {"id", "kind", "position", "yaw_deg"});
    FurnitureSpot spot;
    const json& id = member(s, p, "id");
    if (!id.is_number_integer()) bad(p + ".id", fmt::format("must be an integer, not {}", id.dump()));
    spot.id = id.get<int>();
    const std::string kind = string(s, p, "kind");
    if (kind == "chair") spot.kind = FurnitureKind::Chair;
    else if (kind == "table") spot.kind = FurnitureKind::Table;
    else bad(p + ".kind", fmt::format("'{}' is not one of: chair, table", kind));
    spot.position = point(s, p, "position");
    spot.yawDeg = numberOr(s, p, "yaw_deg", 0.0);
    d.spots.push_back(spot);
  }

  const json& decorations = array(root, "", "decorations", false);
  for (std::size_t i = 0; i < decorations.size(); ++i) {
    const std::string p = indexed("decorations", i);
    const json& dj = decorations[i];
    requireObject(dj, p);
    checkKeys(dj, p, {"name", "wall", "side", "offset", "z", "width", "height", "style"});
    DecorationSpec dec;
    dec.wall = string(dj, p, "wall");
    dec.name = stringOr(dj, p, "name", fmt::format("decoration{}", i));
    const std::string side = string(dj, p, "side");
    if (side == "left") dec.side = WallSide::Left;
    else if (side == "right") dec.side = WallSide::Right;
    else bad(p + ".side", fmt::format("'{}' is not one of: left, right", side));
    dec.offset = number(dj, p, "offset");
    dec.z = numberOr(dj, p, "z", dec.z);
    dec.width = numberOr(dj, p, "width", dec.width);
    dec.height = numberOr(dj, p, "height", dec.height);
    dec.style = stringOr(dj, p, "style", dec.style);
    d.decorations.push_back(std::move(dec));
  }
  return d;
}

std::string fmtNum(double v) { return fmt::format("{:g}", v); }

// Keeps a visible decimal point so that "width 0.0" reads as the number the user typed.
std::string fmtValue(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

void positive(double v, const std::string& path, const char* field) {
  if (!(v > 0.0)) bad(path, fmt::format("{} {} must be positive", field, fmtValue(v)));
}

void check(const Description& d) {
  if (d.version != kDescriptionVersion)
    bad("version", fmt::format("{} is not supported (this build reads version {})", d.version, kDescriptionVersion));
  positive(d.wallHeight, "", "wall_height");
  positive(d.wallThickness, "", "wall_thickness");
  if (!oneOf(floorStyles(), d.floor)) bad("floor", fmt::format("'{}' is not one of: {}", d.floor, joined(floorStyles())));
  if (dictionarySize(d.markerDictionary) == 0)
    bad("markers.dictionary", fmt::format("'{}' is not one of: {}", d.markerDictionary, joined(markerDictionaries())));
  positive(d.markerSize, "markers", "size_m");
  if (d.walls.empty()) bad("walls", "must hold at least one wall");

  std::map<std::string, std::size_t> wallIndex;
  for (std::size_t i = 0; i < d.walls.size(); ++i) {
    const WallSpec& w = d.walls[i];
    const std::string p = indexed("walls", i);
    if (w.name.empty()) bad(p + ".name", "must not be empty");
    if (auto [it, fresh] = wallIndex.emplace(w.name, i); !fresh)
      bad(p + ".name", fmt::format("'{}' is used twice (also walls[{}])", w.name, it->second));
    positive(w.thickness, p, "thickness");
    positive(w.height, p, "height");
    if (w.length() <= w.thickness)
      bad(p, fmt::format("from [{}, {}] to [{}, {}] is {} m long, not longer than its thickness {} m", fmtNum(w.from.x),
                         fmtNum(w.from.y), fmtNum(w.to.x), fmtNum(w.to.y), fmtNum(w.length()), fmtNum(w.thickness)));
    if (!oneOf(paintNames(), w.paint)) bad(p + ".paint", fmt::format("'{}' is not one of: {}", w.paint, joined(paintNames())));
  }

  // Doors: sizes, inside the wall, clear of each other and of the walls that join this one.
  for (std::size_t i = 0; i < d.walls.size(); ++i) {
    const WallSpec& w = d.walls[i];
    const std::string p = indexed("walls", i);
    const std::vector<Junction> junctions = junctionsOf(d, i);
    for (std::size_t k = 0; k < w.doors.size(); ++k) {
      const DoorSpec& door = w.doors[k];
      const std::string dp = p + "." + indexed("doors", k);
      positive(door.width, dp, "width");
      positive(door.height, dp, "height");
      if (door.height > w.height + 1e-9)
        bad(dp, fmt::format("height {} m is more than the wall height {} m", fmtNum(door.height), fmtNum(w.height)));
      const double a = door.offset - door.width / 2, b = door.offset + door.width / 2;
      if (a < -1e-9 || b > w.length() + 1e-9)
        bad(dp, fmt::format("does not fit in its wall '{}': the opening spans [{}, {}] m along a wall {} m long "
                            "(offset is the opening's centre, metres from 'from')",
                            w.name, fmtNum(a), fmtNum(b), fmtNum(w.length())));
      for (const Junction& j : junctions)
        if (a < j.hi - 1e-9 && b > j.lo + 1e-9)
          bad(dp, fmt::format("the opening [{}, {}] m overlaps the wall '{}' that joins '{}' at [{}, {}] m", fmtNum(a),
                              fmtNum(b), d.walls[j.wall].name, w.name, fmtNum(std::max(j.lo, 0.0)),
                              fmtNum(std::min(j.hi, w.length()))));
      for (std::size_t m = 0; m < k; ++m) {
        const DoorSpec& o = w.doors[m];
        if (a < o.offset + o.width / 2 - 1e-9 && b > o.offset - o.width / 2 + 1e-9)
          bad(dp, fmt::format("the opening [{}, {}] m overlaps doors[{}] '{}'", fmtNum(a), fmtNum(b), m, o.name));
      }
      if (door.exit && door.name.empty()) bad(dp + ".name", "an exit needs a name");
    }
  }

  std::set<std::string> roomNames;
  for (std::size_t i = 0; i < d.rooms.size(); ++i) {
    const RoomSpec& r = d.rooms[i];
    const std::string p = indexed("rooms", i);
    if (r.name.empty()) bad(p + ".name", "must not be empty");
    if (!roomNames.insert(r.name).second) bad(p + ".name", fmt::format("'{}' is used twice", r.name));
    if (!(r.max.x > r.min.x && r.max.y > r.min.y))
      bad(p, fmt::format("max [{}, {}] must be above min [{}, {}] in x and y", fmtNum(r.max.x), fmtNum(r.max.y),
                         fmtNum(r.min.x), fmtNum(r.min.y)));
  }

  const int ids = dictionarySize(d.markerDictionary);
  std::map<int, std::size_t> spotIndex;
  const double quad = markerQuadSide(d);
  for (std::size_t i = 0; i < d.spots.size(); ++i) {
    const FurnitureSpot& s = d.spots[i];
    const std::string p = indexed("furniture", i);
    if (s.id < 0 || s.id >= ids) bad(p + ".id", fmt::format("{} is outside {} (ids 0..{})", s.id, d.markerDictionary, ids - 1));
    if (auto [it, fresh] = spotIndex.emplace(s.id, i); !fresh)
      bad(p + ".id", fmt::format("marker id {} is used twice (also furniture[{}])", s.id, it->second));
    if (!d.rooms.empty()) {
      const bool inRoom = std::any_of(d.rooms.begin(), d.rooms.end(), [&](const RoomSpec& r) {
        return s.position.x > r.min.x && s.position.x < r.max.x && s.position.y > r.min.y && s.position.y < r.max.y;
      });
      if (!inRoom) bad(p + ".position", fmt::format("[{}, {}] is in no room", fmtNum(s.position.x), fmtNum(s.position.y)));
    }
    const OrientedRect mq = markerRect(s, quad);
    for (std::size_t w = 0; w < d.walls.size(); ++w)
      if (overlaps(mq, wallRect(d.walls[w])))
        bad(p + ".position", fmt::format("the marker ({} m with its white border) at [{}, {}] overlaps wall '{}'",
                                         fmtNum(quad), fmtNum(s.position.x), fmtNum(s.position.y), d.walls[w].name));
    for (std::size_t m = 0; m < i; ++m)
      if (overlaps(mq, markerRect(d.spots[m], quad)))
        bad(p + ".position", fmt::format("the marker at [{}, {}] overlaps the marker of furniture[{}]",
                                         fmtNum(s.position.x), fmtNum(s.position.y), m));
  }

  for (std::size_t i = 0; i < d.decorations.size(); ++i) {
    const DecorationSpec& dec = d.decorations[i];
    const std::string p = indexed("decorations", i);
    auto it = wallIndex.find(dec.wall);
    if (it == wallIndex.end()) bad(p + ".wall", fmt::format("no wall is named '{}'", dec.wall));
    const WallSpec& w = d.walls[it->second];
    positive(dec.width, p, "width");
    positive(dec.height, p, "height");
    if (!oneOf(decorationStyles(), dec.style))
      bad(p + ".style", fmt::format("'{}' is not one of: {}", dec.style, joined(decorationStyles())));
    const double a = dec.offset - dec.width / 2, b = dec.offset + dec.width / 2;
    const double lo = dec.z - dec.height / 2, hi = dec.z + dec.height / 2;
    if (a < -1e-9 || b > w.length() + 1e-9)
      bad(p, fmt::format("does not fit on wall '{}': it spans [{}, {}] m along a wall {} m long", w.name, fmtNum(a),
                         fmtNum(b), fmtNum(w.length())));
    if (lo < 0.0 || hi > w.height)
      bad(p, fmt::format("spans z [{}, {}] m, outside the wall '{}' (0 to {} m)", fmtNum(lo), fmtNum(hi), w.name,
                         fmtNum(w.height)));
    for (const DoorSpec& door : w.doors)
      if (a < door.offset + door.width / 2 && b > door.offset - door.width / 2 && lo < door.height)
        bad(p, fmt::format("covers the opening of door '{}' in wall '{}'", door.name, w.name));
    for (const Junction& j : junctionsOf(d, it->second))
      if (a < j.hi - 1e-9 && b > j.lo + 1e-9 && j.side == (dec.side == WallSide::Left ? 1 : -1))
        bad(p, fmt::format("[{}, {}] m along wall '{}' runs into the joining wall '{}'", fmtNum(a), fmtNum(b), w.name,
                           d.walls[j.wall].name));
  }
}

core::Error wrap(std::string_view fn, std::string_view source, const std::string& message) {
  return core::fail("building::{}(): {}: {}", fn, source, message);
}

core::Result<Description> parseText(std::string_view text, std::string_view source, std::string_view fn) {
  json root;
  try {
    root = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    // nlohmann's message carries "at line L, column C"; drop its "[json.exception.parse_error.N] " tag.
    std::string what = e.what();
    if (auto pos = what.find("] "); what.rfind("[json.exception", 0) == 0 && pos != std::string::npos)
      what = what.substr(pos + 2);
    return wrap(fn, source, fmt::format("malformed JSON: {}", what));
  }
  try {
    Description d = parse(root);
    check(d);
    for (WallSpec& w : d.walls)
      std::stable_sort(w.doors.begin(), w.doors.end(),
                       [](const DoorSpec& a, const DoorSpec& b) { return a.offset < b.offset; });
    return d;
  } catch (const DescriptionError& e) {
    return wrap(fn, source, e.message);
  } catch (const json::exception& e) {
    return wrap(fn, source, e.what());
  }
}

}  // namespace

double WallSpec::length() const { return glm::length(to - from); }

std::string_view toString(FurnitureKind kind) { return kind == FurnitureKind::Chair ? "chair" : "table"; }

const std::vector<std::string>& paintNames() {
  static const std::vector<std::string> v{"white", "beige", "grey", "blue", "green"};
  return v;
}
const std::vector<std::string>& floorStyles() {
  static const std::vector<std::string> v{"tiles", "wood"};
  return v;
}
const std::vector<std::string>& decorationStyles() {
  static const std::vector<std::string> v{"poster", "picture", "checkerboard", "text"};
  return v;
}
const std::vector<std::string>& markerDictionaries() {
  static const std::vector<std::string> v{"DICT_4X4_50"};
  return v;
}
int dictionarySize(std::string_view dictionary) { return dictionary == "DICT_4X4_50" ? 50 : 0; }

core::Result<Description> parseDescription(std::string_view jsonText, std::string_view source) {
  return parseText(jsonText, source, "parseDescription");
}

core::Result<Description> readDescription(const std::filesystem::path& jsonOrDir) {
  std::error_code ec;
  std::filesystem::path file = jsonOrDir;
  if (std::filesystem::is_directory(jsonOrDir, ec)) file = jsonOrDir / "building.json";
  std::ifstream in(file, std::ios::binary);
  if (!in) return core::fail("building::readDescription(): {}: cannot open the file", file.string());
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return core::fail("building::readDescription(): {}: read error", file.string());
  return parseText(text.str(), file.filename().string(), "readDescription");
}

std::string descriptionProblem(const Description& description) {
  try {
    check(description);
  } catch (const DescriptionError& e) {
    return e.message;
  }
  return {};
}

core::Status validate(const Description& description, std::string_view source) {
  try {
    check(description);
  } catch (const DescriptionError& e) {
    return wrap("validate", source, e.message);
  }
  return {};
}

std::string toJson(const Description& d) {
  using oj = nlohmann::ordered_json;
  oj root;
  root["version"] = d.version;
  root["name"] = d.name;
  root["units"] = "m";
  root["seed"] = d.seed;
  root["wall_height"] = d.wallHeight;
  root["wall_thickness"] = d.wallThickness;
  root["floor"] = d.floor;
  root["markers"] = {{"dictionary", d.markerDictionary}, {"size_m", d.markerSize}};
  oj walls = oj::array();
  for (const WallSpec& w : d.walls) {
    oj wj;
    wj["name"] = w.name;
    wj["from"] = {w.from.x, w.from.y};
    wj["to"] = {w.to.x, w.to.y};
    wj["thickness"] = w.thickness;
    wj["height"] = w.height;
    wj["paint"] = w.paint;
    oj doors = oj::array();
    for (const DoorSpec& door : w.doors)
      doors.push_back({{"name", door.name}, {"offset", door.offset}, {"width", door.width}, {"height", door.height},
                       {"exit", door.exit}});
    wj["doors"] = std::move(doors);
    walls.push_back(std::move(wj));
  }
  root["walls"] = std::move(walls);
  oj rooms = oj::array();
  for (const RoomSpec& r : d.rooms)
    rooms.push_back({{"name", r.name}, {"kind", r.kind}, {"min", {r.min.x, r.min.y}}, {"max", {r.max.x, r.max.y}}});
  root["rooms"] = std::move(rooms);
  oj spots = oj::array();
  for (const FurnitureSpot& s : d.spots)
    spots.push_back({{"id", s.id}, {"kind", std::string(toString(s.kind))}, {"position", {s.position.x, s.position.y}},
                     {"yaw_deg", s.yawDeg}});
  root["furniture"] = std::move(spots);
  oj decorations = oj::array();
  for (const DecorationSpec& dec : d.decorations)
    decorations.push_back({{"name", dec.name}, {"wall", dec.wall}, {"side", dec.side == WallSide::Left ? "left" : "right"},
                           {"offset", dec.offset}, {"z", dec.z}, {"width", dec.width}, {"height", dec.height},
                           {"style", dec.style}});
  root["decorations"] = std::move(decorations);
  return root.dump(2) + "\n";
}

core::Status writeDescription(const Description& description, const std::filesystem::path& path) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return core::fail("building::writeDescription(): {}: cannot create the file", tmp.string());
    out << toJson(description);
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return core::fail("building::writeDescription(): {}: write error", tmp.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return core::fail("building::writeDescription(): {}: cannot rename the temporary: {}", path.string(), ec.message());
  }
  return {};
}

}  // namespace bsvr::building
