#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "bsvr/scenario/Simulation.h"

namespace bsvr::scenario {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFn = "scenario::readRun()";

// CSV rows (header skipped), fields split on commas; errors name the file and line.
core::Result<std::vector<std::vector<std::string>>> readCsv(const fs::path& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) return core::fail("{}: {}: cannot open", kFn, path.string());
  std::vector<std::vector<std::string>> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() != columns)
      return core::fail("{}: {}:{}: {} fields, expected {}", kFn, path.string(), n, f.size(), columns);
    rows.push_back(std::move(f));
  }
  return rows;
}

core::Result<double> number(const std::string& s, const fs::path& path) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    return core::fail("{}: {}: '{}' is not a number", kFn, path.string(), s);
  }
}

// Index of the time sample at or before t (clamped).
std::size_t sampleAt(const std::vector<double>& times, double t) {
  if (times.empty()) return 0;
  auto it = std::upper_bound(times.begin(), times.end(), t + 1e-9);
  if (it == times.begin()) return 0;
  return static_cast<std::size_t>(it - times.begin() - 1);
}

std::size_t timeIndex(std::vector<double>& times, double t) {
  if (times.empty() || t > times.back() + 1e-9) times.push_back(t);
  return sampleAt(times, t);
}

}  // namespace

RunState RunData::at(double t) const {
  RunState s;
  s.time = t;
  if (times.empty()) return s;
  const std::size_t i = sampleAt(times, t);
  s.time = times[i];
  if (i < targetSamples.size())
    for (const auto& [id, pb] : targetSamples[i]) {
      s.poses[id] = pb.first;
      s.burnt[id] = pb.second;
    }
  if (i < groundSamples.size()) s.groundDisplacement = groundSamples[i];
  if (i < fireSamples.size()) s.fires = fireSamples[i];
  if (i < roomSamples.size()) s.rooms = roomSamples[i];
  if (i < peopleSamples.size()) s.people = peopleSamples[i];
  return s;
}

core::Result<RunData> readRun(const fs::path& runDir) {
  RunData run;
  run.dir = runDir;
  const fs::path runJson = runDir / "run.json";
  std::ifstream in(runJson);
  if (!in) return core::fail("{}: {}: cannot open (not a `bsvr simulate` run folder?)", kFn, runJson.string());
  json j;
  std::vector<RunState::RoomState> roomInfo;
  try {
    j = json::parse(in);
    if (j.at("version").get<int>() != 1) return core::fail("{}: {}: version: expected 1", kFn, runJson.string());
    if (j.contains("map")) run.mapDir = fs::path(j["map"].get<std::string>());
    run.groundPlane = j.value("ground_plane", false);
    if (j.contains("floorplan")) run.floorplan = fs::path(j["floorplan"].get<std::string>());
    run.durationS = j.at("simulated_s").get<double>();
    run.completed = j.at("completed").get<bool>();
    for (const auto& t : j.at("targets")) {
      RunTargetInfo info;
      info.id = t.at("id").get<std::string>();
      if (t.contains("model")) {
        info.model = t["model"].get<std::string>();
        info.modelUnits = t.value("units", std::string("m"));
        info.modelScale = t.value("scale", 1.0);
        info.modelUpAxis = t.value("up_axis", std::string("z"))[0];
        info.baseCentreOrigin = t.value("origin", std::string("base_centre")) == "base_centre";
        info.yawOffsetDeg = t.value("yaw_offset_deg", 0.0);
        info.piece = t.value("piece", -1);
      } else {
        info.shape = t.at("shape").get<std::string>();
        const auto s = t.at("size_m").get<std::vector<double>>();
        if (s.size() != 3) return core::fail("{}: {}: targets: size_m needs 3 values", kFn, runJson.string());
        info.size = {s[0], s[1], s[2]};
      }
      run.targets.push_back(info);
    }
    if (j.contains("rooms"))
      for (const auto& r : j["rooms"]) {
        RunState::RoomState rs;
        rs.name = r.at("name").get<std::string>();
        for (const auto& p : r.at("polygon")) rs.polygon.push_back({p.at(0).get<double>(), p.at(1).get<double>()});
        rs.floorZ = r.value("floor_z", 0.0);
        rs.ceilingM = r.value("ceiling_height_m", 2.5);
        rs.layerHeightM = rs.ceilingM;
        roomInfo.push_back(rs);
      }
  } catch (const json::exception& e) {
    return core::fail("{}: {}: {}", kFn, runJson.string(), e.what());
  }

  auto rows = readCsv(runDir / "targets.csv", 10);
  if (!rows) return rows.error();
  for (const auto& r : *rows) {
    double v[9];
    for (int k = 0; k < 9; ++k) {
      auto x = number(r[k == 0 ? 0 : k + 1], runDir / "targets.csv");
      if (!x) return x.error();
      v[k] = *x;
    }
    const std::size_t i = timeIndex(run.times, v[0]);
    if (run.targetSamples.size() <= i) run.targetSamples.resize(i + 1);
    core::Pose p;
    p.setTranslation({v[1], v[2], v[3]});
    p.setRotation(glm::dquat(v[7], v[4], v[5], v[6]));
    run.targetSamples[i][r[1]] = {p, v[8]};
  }
  run.groundSamples.assign(run.times.size(), glm::dvec3(0.0));
  auto ground = readCsv(runDir / "ground.csv", 4);
  if (!ground) return ground.error();
  for (const auto& r : *ground) {
    double v[4];
    for (int k = 0; k < 4; ++k) {
      auto x = number(r[k], runDir / "ground.csv");
      if (!x) return x.error();
      v[k] = *x;
    }
    const std::size_t i = timeIndex(run.times, v[0]);
    if (run.groundSamples.size() <= i) run.groundSamples.resize(i + 1);
    run.groundSamples[i] = {v[1], v[2], v[3]};
  }
  run.fireSamples.assign(run.times.size(), {});
  auto fires = readCsv(runDir / "fires.csv", 6);
  if (!fires) return fires.error();
  for (const auto& r : *fires) {
    double v[6] = {0, 0, 0, 0, 0, 0};
    for (int k : {0, 2, 3, 4, 5}) {
      auto x = number(r[k], runDir / "fires.csv");
      if (!x) return x.error();
      v[k] = *x;
    }
    const std::size_t i = timeIndex(run.times, v[0]);
    if (run.fireSamples.size() <= i) run.fireSamples.resize(i + 1);
    run.fireSamples[i].push_back({{v[2], v[3], v[4]}, v[5]});
  }
  run.roomSamples.assign(run.times.size(), roomInfo);
  auto rooms = readCsv(runDir / "rooms.csv", 8);
  if (!rooms) return rooms.error();
  for (const auto& r : *rooms) {
    double v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (int k : {0, 2, 3, 5}) {
      auto x = number(r[k], runDir / "rooms.csv");
      if (!x) return x.error();
      v[k] = *x;
    }
    const std::size_t i = timeIndex(run.times, v[0]);
    if (run.roomSamples.size() <= i) run.roomSamples.resize(i + 1, roomInfo);
    for (RunState::RoomState& rs : run.roomSamples[i])
      if (rs.name == r[1]) {
        rs.layerHeightM = v[2];
        rs.temperatureC = v[3];
        rs.extinctionPerM = v[5];
      }
  }
  // People (runs with agents; older runs have no trajectories.csv).
  run.peopleSamples.assign(run.times.size(), {});
  if (fs::exists(runDir / "trajectories.csv")) {
    auto people = readCsv(runDir / "trajectories.csv", 8);
    if (!people) return people.error();
    for (const auto& r : *people) {
      double v[5] = {0, 0, 0, 0, 0};
      for (int k : {0, 2, 3, 4}) {
        auto x = number(r[k], runDir / "trajectories.csv");
        if (!x) return x.error();
        v[k] = *x;
      }
      const std::size_t i = timeIndex(run.times, v[0]);
      if (run.peopleSamples.size() <= i) run.peopleSamples.resize(i + 1);
      run.peopleSamples[i].push_back({r[1], static_cast<int>(v[2]), {v[3], v[4]}, r[7]});
    }
  }
  return run;
}

}  // namespace bsvr::scenario
