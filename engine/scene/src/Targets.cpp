#include "bsvr/scene/Targets.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace bsvr::scene {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Field errors collect the JSON path so the message can say exactly what is wrong where.
struct Parser {
  std::string file;
  std::string error;

  bool fail(const std::string& field, const std::string& what) {
    if (error.empty()) error = "scene::readTargets(): " + file + ": " + field + ": " + what;
    return false;
  }
  bool number(const json& j, const std::string& field, double& out) {
    if (!j.is_number()) return fail(field, "expected a number");
    out = j.get<double>();
    if (!std::isfinite(out)) return fail(field, "not a finite number");
    return true;
  }
  bool integer(const json& j, const std::string& field, int& out) {
    if (!j.is_number_integer()) return fail(field, "expected an integer");
    const auto v = j.get<long long>();
    if (v < 0 || v > 1000000) return fail(field, "marker id out of range 0..1000000");
    out = static_cast<int>(v);
    return true;
  }
  bool string(const json& j, const std::string& field, std::string& out) {
    if (!j.is_string()) return fail(field, "expected a string");
    out = j.get<std::string>();
    return true;
  }
  bool boolean(const json& j, const std::string& field, bool& out) {
    if (!j.is_boolean()) return fail(field, "expected true or false");
    out = j.get<bool>();
    return true;
  }
};

bool parseTarget(Parser& p, const json& t, const std::string& at, const fs::path& baseDir, TargetSpec& spec) {
  if (!t.is_object()) return p.fail(at, "expected an object");
  static const std::set<std::string> known = {"marker", "markers", "name", "model", "units", "scale", "up_axis",
                                              "origin", "yaw_offset_deg", "mass_kg", "density_kg_m3", "friction",
                                              "restitution", "combustible", "material"};
  for (const auto& [key, value] : t.items())
    if (!known.count(key)) return p.fail(at + "." + key, "unknown key");
  if (t.contains("marker") == t.contains("markers"))
    return p.fail(at, "give exactly one of \"marker\" (an id) or \"markers\" (a list of ids)");
  if (t.contains("marker")) {
    int id = 0;
    if (!p.integer(t["marker"], at + ".marker", id)) return false;
    spec.markers.push_back(id);
  } else {
    if (!t["markers"].is_array() || t["markers"].empty()) return p.fail(at + ".markers", "expected a non-empty list of ids");
    for (std::size_t i = 0; i < t["markers"].size(); ++i) {
      int id = 0;
      if (!p.integer(t["markers"][i], at + ".markers[" + std::to_string(i) + "]", id)) return false;
      spec.markers.push_back(id);
    }
  }
  if (!t.contains("model")) return p.fail(at + ".model", "missing (the model file to place)");
  std::string model;
  if (!p.string(t["model"], at + ".model", model)) return false;
  if (model.empty()) return p.fail(at + ".model", "empty path");
  spec.model = fs::path(model).is_absolute() ? fs::path(model) : (baseDir / model).lexically_normal();
  std::error_code ec;
  if (!fs::is_regular_file(spec.model, ec)) return p.fail(at + ".model", "no such file: " + spec.model.string());
  spec.name = spec.model.stem().string();
  if (t.contains("name") && !p.string(t["name"], at + ".name", spec.name)) return false;
  if (spec.name.empty()) return p.fail(at + ".name", "empty");
  if (t.contains("units")) {
    if (!p.string(t["units"], at + ".units", spec.units)) return false;
    if (!unitToMetres(spec.units)) return p.fail(at + ".units", "'" + spec.units + "' is not one of m, cm, mm, in, ft");
  }
  if (t.contains("scale")) {
    if (!p.number(t["scale"], at + ".scale", spec.scale)) return false;
    if (spec.scale <= 0.0) return p.fail(at + ".scale", "must be > 0");
  }
  if (t.contains("up_axis")) {
    std::string up;
    if (!p.string(t["up_axis"], at + ".up_axis", up)) return false;
    if (up != "z" && up != "y") return p.fail(at + ".up_axis", "'" + up + "' is not z or y");
    spec.upAxis = up[0];
  }
  if (t.contains("origin")) {
    std::string origin;
    if (!p.string(t["origin"], at + ".origin", origin)) return false;
    if (origin != "base_centre" && origin != "model")
      return p.fail(at + ".origin", "'" + origin + "' is not base_centre or model");
    spec.baseCentreOrigin = origin == "base_centre";
  }
  if (t.contains("yaw_offset_deg") && !p.number(t["yaw_offset_deg"], at + ".yaw_offset_deg", spec.yawOffsetDeg))
    return false;
  PhysicalProperties& ph = spec.physics;
  if (t.contains("mass_kg") && t.contains("density_kg_m3"))
    return p.fail(at, "give mass_kg or density_kg_m3, not both");
  double v = 0.0;
  if (t.contains("mass_kg")) {
    if (!p.number(t["mass_kg"], at + ".mass_kg", v)) return false;
    if (v <= 0.0) return p.fail(at + ".mass_kg", "must be > 0");
    ph.massKg = v;
  }
  if (t.contains("density_kg_m3")) {
    if (!p.number(t["density_kg_m3"], at + ".density_kg_m3", v)) return false;
    if (v <= 0.0) return p.fail(at + ".density_kg_m3", "must be > 0");
    ph.densityKgM3 = v;
  }
  if (t.contains("friction")) {
    if (!p.number(t["friction"], at + ".friction", ph.friction)) return false;
    if (ph.friction < 0.0) return p.fail(at + ".friction", "must be >= 0");
  }
  if (t.contains("restitution")) {
    if (!p.number(t["restitution"], at + ".restitution", ph.restitution)) return false;
    if (ph.restitution < 0.0 || ph.restitution > 1.0) return p.fail(at + ".restitution", "must be within 0..1");
  }
  if (t.contains("combustible") && !p.boolean(t["combustible"], at + ".combustible", ph.combustible)) return false;
  if (t.contains("material") && !p.string(t["material"], at + ".material", ph.material)) return false;
  return true;
}

}  // namespace

const TargetSpec* TargetsFile::find(int id) const {
  for (const TargetSpec& t : targets)
    for (int m : t.markers)
      if (m == id) return &t;
  return nullptr;
}

std::optional<double> unitToMetres(const std::string& units) {
  static const std::map<std::string, double> table = {
      {"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}, {"ft", 0.3048}};
  auto it = table.find(units);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

core::Result<TargetsFile> parseTargets(const std::string& text, const fs::path& path, const fs::path& baseDir) {
  Parser p{path.string(), {}};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    return core::fail("scene::readTargets(): {}: not valid JSON: {}", path.string(), e.what());
  }
  TargetsFile out;
  out.path = path;
  if (!j.is_object()) return core::fail("scene::readTargets(): {}: expected a JSON object", path.string());
  for (const auto& [key, value] : j.items())
    if (key != "version" && key != "dictionary" && key != "marker_size_m" && key != "targets")
      return core::fail("scene::readTargets(): {}: {}: unknown key", path.string(), key);
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<int>() != 1)
    return core::fail("scene::readTargets(): {}: version: expected 1", path.string());
  if (j.contains("dictionary") && !p.string(j["dictionary"], "dictionary", out.dictionary)) return core::fail("{}", p.error);
  if (j.contains("marker_size_m")) {
    double s = 0.0;
    if (!p.number(j["marker_size_m"], "marker_size_m", s)) return core::fail("{}", p.error);
    if (s <= 0.0) return core::fail("scene::readTargets(): {}: marker_size_m: must be > 0", path.string());
    out.markerSizeM = s;
  }
  if (!j.contains("targets") || !j["targets"].is_array())
    return core::fail("scene::readTargets(): {}: targets: expected a list", path.string());
  std::map<int, std::size_t> owner;
  for (std::size_t i = 0; i < j["targets"].size(); ++i) {
    const std::string at = "targets[" + std::to_string(i) + "]";
    TargetSpec spec;
    if (!parseTarget(p, j["targets"][i], at, baseDir, spec)) return core::fail("{}", p.error);
    for (int id : spec.markers) {
      auto [it, fresh] = owner.emplace(id, i);
      if (!fresh)
        return core::fail("scene::readTargets(): {}: {}: marker {} is already placed by targets[{}]", path.string(), at,
                          id, it->second);
    }
    out.targets.push_back(std::move(spec));
  }
  return out;
}

core::Result<TargetsFile> readTargets(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail("scene::readTargets(): {}: cannot open", path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return parseTargets(ss.str(), path, path.parent_path());
}

}  // namespace bsvr::scene
