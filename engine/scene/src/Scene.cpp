#include "bsvr/scene/Scene.h"

#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "bsvr/scene/TargetModel.h"

namespace bsvr::scene {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Relative to `base` when the two share a root, else absolute.
std::string relativeTo(const fs::path& target, const fs::path& base) {
  std::error_code ec;
  const fs::path abs = fs::absolute(target, ec);
  const fs::path rel = abs.lexically_relative(fs::absolute(base, ec));
  return rel.empty() ? abs.generic_string() : rel.generic_string();
}

bool finitePose(const core::Pose& p) {
  const glm::dvec3 t = p.translation();
  const glm::dquat q = p.rotation();
  return std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) && std::isfinite(q.w) && std::isfinite(q.x) &&
         std::isfinite(q.y) && std::isfinite(q.z);
}

}  // namespace

double markerYaw(const core::Pose& worldFromMarker) {
  const glm::dvec3 x = worldFromMarker.rotation() * glm::dvec3(1, 0, 0);
  return std::atan2(x.y, x.x);
}

core::Result<Scene> placeTargets(const fs::path& mapDir, const std::vector<DetectedMarker>& markers,
                                 const TargetsFile& targets, PlacementReport& report) {
  Scene scene;
  std::error_code ec;
  scene.mapDir = fs::absolute(mapDir, ec);
  std::set<int> seen;
  std::vector<DetectedMarker> sorted = markers;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  for (const DetectedMarker& m : sorted) {
    if (!seen.insert(m.id).second)
      return core::fail("scene::placeTargets(): marker {} was given twice (merge detections first)", m.id);
    if (!finitePose(m.worldFromMarker))
      return core::fail("scene::placeTargets(): marker {}: the pose is not finite", m.id);
    const TargetSpec* spec = targets.find(m.id);
    if (!spec) {
      report.unknownIds.push_back(m.id);
      continue;
    }
    auto prepared = prepareTarget(*spec);
    if (!prepared) return prepared.error();
    PlacedTarget t;
    t.marker = m.id;
    t.id = spec->name + "_" + std::to_string(m.id);
    t.spec = *spec;
    t.spec.markers = {m.id};
    const glm::dvec3 c = m.worldFromMarker.translation();
    t.pose = core::Pose::fromXYYaw(c.x, c.y, markerYaw(m.worldFromMarker), c.z);
    t.size = prepared->size;
    t.massKg = prepared->massKg;
    t.volumeM3 = prepared->volumeM3;
    t.source = m.source;
    t.observations = m.observations;
    scene.targets.push_back(std::move(t));
    ++report.placed;
  }
  for (const TargetSpec& spec : targets.targets)
    for (int id : spec.markers)
      if (!seen.count(id)) report.notDetected.push_back(id);
  std::sort(report.notDetected.begin(), report.notDetected.end());
  if (!report.unknownIds.empty()) {
    std::string ids;
    for (int id : report.unknownIds) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    report.warnings.push_back("markers detected but not in " + targets.path.string() + ": " + ids);
  }
  if (!report.notDetected.empty()) {
    std::string ids;
    for (int id : report.notDetected) ids += (ids.empty() ? "" : ", ") + std::to_string(id);
    report.warnings.push_back("markers in " + targets.path.string() + " never detected: " + ids);
  }
  return scene;
}

core::Status writeScene(const Scene& scene, const fs::path& path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  json j;
  j["version"] = 1;
  j["units"] = "m";
  j["z_up"] = true;
  j["map"] = relativeTo(scene.mapDir, dir);
  j["targets"] = json::array();
  for (const PlacedTarget& t : scene.targets) {
    const glm::dvec3 p = t.pose.translation();
    json o;
    o["id"] = t.id;
    o["marker"] = t.marker;
    o["name"] = t.spec.name;
    o["model"] = relativeTo(t.spec.model, dir);
    o["units"] = t.spec.units;
    o["scale"] = t.spec.scale;
    o["up_axis"] = std::string(1, t.spec.upAxis);
    o["origin"] = t.spec.baseCentreOrigin ? "base_centre" : "model";
    o["yaw_offset_deg"] = t.spec.yawOffsetDeg;
    o["position"] = {p.x, p.y, p.z};
    o["yaw_deg"] = glm::degrees(markerYaw(t.pose));
    o["size_m"] = {t.size.x, t.size.y, t.size.z};
    o["mass_kg"] = t.massKg;
    o["volume_m3"] = t.volumeM3;
    o["friction"] = t.spec.physics.friction;
    o["restitution"] = t.spec.physics.restitution;
    o["combustible"] = t.spec.physics.combustible;
    o["material"] = t.spec.physics.material;
    o["source"] = t.source;
    o["observations"] = t.observations;
    j["targets"].push_back(o);
  }
  std::error_code ec;
  if (!dir.empty()) fs::create_directories(dir, ec);
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return core::fail("scene::writeScene(): {}: cannot write", tmp.string());
    out << j.dump(2) << "\n";
    if (!out) return core::fail("scene::writeScene(): {}: write failed (disk full?)", tmp.string());
  }
  fs::rename(tmp, path, ec);
  if (ec) return core::fail("scene::writeScene(): {}: cannot rename into place: {}", path.string(), ec.message());
  return {};
}

core::Result<Scene> readScene(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail("scene::readScene(): {}: cannot open", path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  json j;
  try {
    j = json::parse(ss.str());
  } catch (const json::parse_error& e) {
    return core::fail("scene::readScene(): {}: not valid JSON: {}", path.string(), e.what());
  }
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string field;
  try {
    field = "version";
    if (j.at("version").get<int>() != 1) return core::fail("scene::readScene(): {}: version: expected 1", path.string());
    field = "units";
    if (j.contains("units") && j["units"].get<std::string>() != "m")
      return core::fail("scene::readScene(): {}: units: expected \"m\"", path.string());
    Scene scene;
    field = "map";
    scene.mapDir = (dir / j.at("map").get<std::string>()).lexically_normal();
    field = "targets";
    const json& list = j.at("targets");
    if (!list.is_array()) return core::fail("scene::readScene(): {}: targets: expected a list", path.string());
    std::set<std::string> ids;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const json& o = list[i];
      const std::string at = "targets[" + std::to_string(i) + "]";
      PlacedTarget t;
      field = at + ".id";
      t.id = o.at("id").get<std::string>();
      if (t.id.empty() || !ids.insert(t.id).second)
        return core::fail("scene::readScene(): {}: {}: empty or repeated id '{}'", path.string(), field, t.id);
      field = at + ".marker";
      t.marker = o.value("marker", -1);
      field = at + ".name";
      t.spec.name = o.value("name", t.id);
      field = at + ".model";
      t.spec.model = (dir / o.at("model").get<std::string>()).lexically_normal();
      if (!fs::is_regular_file(t.spec.model))
        return core::fail("scene::readScene(): {}: {}: no such file: {}", path.string(), field, t.spec.model.string());
      field = at + ".units";
      t.spec.units = o.value("units", std::string("m"));
      if (!unitToMetres(t.spec.units))
        return core::fail("scene::readScene(): {}: {}: unknown unit '{}'", path.string(), field, t.spec.units);
      field = at + ".scale";
      t.spec.scale = o.value("scale", 1.0);
      field = at + ".up_axis";
      const std::string up = o.value("up_axis", std::string("z"));
      if (up != "z" && up != "y") return core::fail("scene::readScene(): {}: {}: not z or y", path.string(), field);
      t.spec.upAxis = up[0];
      field = at + ".origin";
      t.spec.baseCentreOrigin = o.value("origin", std::string("base_centre")) == "base_centre";
      field = at + ".yaw_offset_deg";
      t.spec.yawOffsetDeg = o.value("yaw_offset_deg", 0.0);
      field = at + ".position";
      const auto pos = o.at("position").get<std::vector<double>>();
      if (pos.size() != 3) return core::fail("scene::readScene(): {}: {}: expected [x, y, z]", path.string(), field);
      field = at + ".yaw_deg";
      const double yaw = o.at("yaw_deg").get<double>();
      if (!std::isfinite(yaw) || !std::isfinite(pos[0]) || !std::isfinite(pos[1]) || !std::isfinite(pos[2]))
        return core::fail("scene::readScene(): {}: {}: not finite", path.string(), at);
      t.pose = core::Pose::fromXYYaw(pos[0], pos[1], glm::radians(yaw), pos[2]);
      field = at + ".size_m";
      if (o.contains("size_m")) {
        const auto s = o["size_m"].get<std::vector<double>>();
        if (s.size() == 3) t.size = {s[0], s[1], s[2]};
      }
      field = at + ".mass_kg";
      t.massKg = o.value("mass_kg", 0.0);
      t.spec.physics.massKg = t.massKg > 0.0 ? std::optional<double>(t.massKg) : std::nullopt;
      field = at + ".volume_m3";
      t.volumeM3 = o.value("volume_m3", 0.0);
      field = at + ".friction";
      t.spec.physics.friction = o.value("friction", 0.5);
      field = at + ".restitution";
      t.spec.physics.restitution = o.value("restitution", 0.1);
      field = at + ".combustible";
      t.spec.physics.combustible = o.value("combustible", false);
      field = at + ".material";
      t.spec.physics.material = o.value("material", std::string());
      field = at + ".source";
      t.source = o.value("source", std::string("manual"));
      field = at + ".observations";
      t.observations = o.value("observations", 0);
      if (t.marker >= 0) t.spec.markers = {t.marker};
      scene.targets.push_back(std::move(t));
    }
    return scene;
  } catch (const json::exception& e) {
    return core::fail("scene::readScene(): {}: {}: {}", path.string(), field, e.what());
  }
}

}  // namespace bsvr::scene
