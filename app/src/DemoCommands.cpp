// app: `bsvr demo` — the main job on a sample building, in one command, stage by stage:
//   1 building    generate the ground truth, the furniture models and overview images
//   2 capture     the simulated ARC drives the paper's route and records RGB-D + panoramas
//   3 map         the mapper (a background MapJob) fuses the frames into a map bundle
//   4 polygonize  planes as textured polygons (polygons.glb) in the bundle
//   5 place       ArUco markers in the panoramas -> chairs and tables placed (scene.json)
//   6 scenario    the drill template resolved against the outputs above (scenario.json)
//   7 simulate    physics, earthquake, fire and smoke, the crowd (the run folder, drill pictures)
//   8 report      plots, summary.json and report.html
// Every stage writes into NAME.partial and renames it onto its output at the end, then records a
// stamp (OUT/.demo/NAME.json) with a hash of its inputs and options (chained through the stages
// before it). A later run with the same OUT reuses a stage whose stamp matches and whose outputs
// exist; a stage cut off by Ctrl-C has no stamp, so it is redone. --force redoes everything.
//
// Why the capture is reduced: the paper's full job (frontier exploration, then the whole route at
// 30 Hz RGB-D with 4096 panoramas) takes most of an hour of CPU rendering on a small machine. The
// demo (a) localises on the building's own grid (what `bsvr capture --grid` does: exploration
// skipped), (b) drives the route's forward pass only (the reverse pass looks at the same walls
// from the other side; the 360-degree panoramas see the floor markers either way), (c) records
// RGB-D at 1 Hz (a frame every ~20 cm at the route's pace, plenty for a 5 cm map), (d) 2048-pixel
// panoramas every 1.5 m (markers 0.2 m wide stay readable to ~3 m). --quick drives twelve seconds
// in the meeting room only.
#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <system_error>
#include <thread>

#include "Commands.h"
#include "Scene.h"
#include "bsvr/building/Description.h"
#include "bsvr/building/FurnitureModels.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Log.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/capture/CaptureSession.h"
#include "bsvr/mapping/mapper/MapJob.h"
#include "bsvr/mapping/markers/MarkerMap.h"
#include "bsvr/mapping/polygon/Polygonizer.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteImage.h"
#include "bsvr/render/Context.h"
#include "bsvr/render/Renderer.h"
#include "bsvr/report/Report.h"
#include "bsvr/scenario/Scenario.h"
#include "bsvr/scenario/Simulation.h"
#include "bsvr/scene/Scene.h"
#include "bsvr/scene/Targets.h"
#include "bsvr/sim/SimulatedRobot.h"

namespace bsvr::app {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {
using Clock = std::chrono::steady_clock;
constexpr int kStages = 8;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// FNV-1a, 64 bit: a stage's inputs in a few bytes of stamp (not security, just "did anything change").
class InputHash {
 public:
  InputHash& add(std::string_view s) {
    for (unsigned char c : s) m_h = (m_h ^ c) * 1099511628211ull;
    m_h = (m_h ^ 0xffu) * 1099511628211ull;  // separator: "ab" + "c" differs from "a" + "bc"
    return *this;
  }
  // The file's bytes, or its absence.
  InputHash& addFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return add("missing:" + p.string());
    std::ostringstream ss;
    ss << in.rdbuf();
    return add(p.filename().string()).add(ss.str());
  }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(m_h));
    return buf;
  }

 private:
  std::uint64_t m_h = 1469598103934665603ull;
};

// The bar of each library task, prefixed with the stage ("[3/8] "); an optional hook sees every
// update (the capture stops itself after the route's forward pass through it).
class StageProgress final : public core::Progress {
 public:
  explicit StageProgress(std::string prefix) : m_prefix(std::move(prefix)) {}
  std::function<void(StageProgress&)> hook;

 protected:
  void onUpdate(bool finished) override {
    // A new task, or the same one begun again after it ended: a new bar.
    if (!m_bar || task() != m_shown || (m_ended && !finished)) {
      if (m_bar && !m_ended) m_bar->end();
      m_bar = std::make_unique<core::ConsoleProgress>();
      m_shown = task();
      m_ended = false;
      m_bar->begin(m_prefix + task(), total());
    }
    if (!m_ended) {
      m_bar->set(done());
      if (finished) {
        m_bar->end();
        m_ended = true;
      }
    }
    if (hook) hook(*this);
  }

 private:
  std::string m_prefix, m_shown;
  std::unique_ptr<core::ConsoleProgress> m_bar;
  bool m_ended = false;
};

struct StageResult {
  std::string note;  // one line: what came out
};

struct StageRecord {
  std::string name;
  double seconds = 0.0;
  bool reused = false;
  std::string note;
};

core::Status removeAll(const fs::path& p) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) return core::fail("bsvr demo: cannot remove {}: {}", p.string(), ec.message());
  return {};
}

// NAME.partial next to `final`, emptied.
core::Result<fs::path> partialFor(const fs::path& final) {
  fs::path p = final;
  p += ".partial";
  if (core::Status s = removeAll(p); !s) return s.error();
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) return core::fail("bsvr demo: cannot create {}: {}", p.string(), ec.message());
  return p;
}

core::Status commitDir(const fs::path& partial, const fs::path& final) {
  if (core::Status s = removeAll(final); !s) return s;
  std::error_code ec;
  fs::rename(partial, final, ec);
  if (ec) return core::fail("bsvr demo: cannot rename {} to {}: {}", partial.string(), final.string(), ec.message());
  return {};
}

core::Result<json> readJsonFile(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return core::fail("bsvr demo: {}: cannot read", p.string());
  try {
    return json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const std::exception& e) {
    return core::fail("bsvr demo: {}: {}", p.string(), e.what());
  }
}

core::Status writeTextFile(const fs::path& p, const std::string& text) {
  fs::path tmp = p;
  tmp += ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) return core::fail("bsvr demo: {}: cannot write", tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) return core::fail("bsvr demo: cannot rename {} to {}: {}", tmp.string(), p.string(), ec.message());
  return {};
}

fs::path externalDataDir() {
  if (const char* env = std::getenv("BSVR_EXTERNAL_DATA"); env && *env) return env;
#ifdef BSVR_EXTERNAL_DATA_DIR
  return BSVR_EXTERNAL_DATA_DIR;
#else
  return fs::path(BSVR_SOURCE_DIR) / "../shared/data";
#endif
}

// The occupancy grid as an image (free white, occupied black, unknown grey), north up.
core::ImageU8 gridImage(const core::OccupancyGrid& grid) {
  core::ImageU8 img(grid.width(), grid.height(), 3, 0);
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      const core::CellState s = grid.state(x, y);
      const std::uint8_t v = s == core::CellState::Free ? 255 : s == core::CellState::Occupied ? 0 : 160;
      for (int c = 0; c < 3; ++c) img.at(x, grid.height() - 1 - y, c) = v;
    }
  return img;
}

// Dark caps over the occupied cells, drawn just above the walls in the plan view: from straight above
// a 0.1 m wall is a hairline in the wall's own paint, and a plan reads by its dark walls.
core::Mesh wallCaps(const core::OccupancyGrid& grid, float z) {
  core::Mesh caps;
  caps.name = "wall caps";
  core::Material m;
  m.baseColor = glm::vec4(0.03f, 0.03f, 0.035f, 1.0f);
  caps.materials.push_back(m);
  const float r = static_cast<float>(grid.resolution());
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.state(x, y) != core::CellState::Occupied) continue;
      const glm::dvec2 c = grid.cellCentre(x, y);
      const auto base = static_cast<std::uint32_t>(caps.positions.size());
      for (const glm::vec2 d : {glm::vec2(-0.5f, -0.5f), glm::vec2(0.5f, -0.5f), glm::vec2(0.5f, 0.5f), glm::vec2(-0.5f, 0.5f)}) {
        caps.positions.emplace_back(static_cast<float>(c.x) + d.x * r, static_cast<float>(c.y) + d.y * r, z);
        caps.normals.emplace_back(0.0f, 0.0f, 1.0f);
      }
      for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) caps.indices.push_back(base + i);
    }
  return caps;
}

// Where the people walk: the building's floor plan (engine/crowd's floorplan.json) from its own
// description — each room of layout.json inside its walls, each door of building.json as an opening
// through its wall (overlapping both rooms), and outside each exit door of layout.json an exit
// polygon 0.6 m deep, named like the door.
core::Result<json> buildingFloorPlan(const fs::path& buildingDir) {
  auto layout = readJsonFile(buildingDir / "layout.json");
  if (!layout) return layout.error();
  auto desc = readJsonFile(buildingDir / "building.json");
  if (!desc) return desc.error();
  try {
    const double defaultThickness = desc->value("wall_thickness", 0.1);
    auto rect = [](glm::dvec2 c, glm::dvec2 along, glm::dvec2 across, double halfAlong, double from, double to) {
      json ring = json::array();
      for (const glm::dvec2 p : {c - halfAlong * along + from * across, c + halfAlong * along + from * across,
                                 c + halfAlong * along + to * across, c - halfAlong * along + to * across})
        ring.push_back({p.x, p.y});
      return ring;
    };
    json walkable = json::array();
    const double inset = 0.5 * defaultThickness;
    for (const auto& r : (*layout)["rooms"]) {
      const glm::dvec2 lo(r["min"][0].get<double>() + inset, r["min"][1].get<double>() + inset);
      const glm::dvec2 hi(r["max"][0].get<double>() - inset, r["max"][1].get<double>() - inset);
      walkable.push_back({{"outer", {{lo.x, lo.y}, {hi.x, lo.y}, {hi.x, hi.y}, {lo.x, hi.y}}}});
    }
    json exits = json::array();
    for (const auto& w : (*desc)["walls"]) {
      if (!w.contains("doors")) continue;
      const glm::dvec2 from(w["from"][0].get<double>(), w["from"][1].get<double>());
      const glm::dvec2 to(w["to"][0].get<double>(), w["to"][1].get<double>());
      const glm::dvec2 along = glm::normalize(to - from), across(-along.y, along.x);
      const double half = 0.5 * w.value("thickness", defaultThickness);
      for (const auto& d : w["doors"]) {
        const glm::dvec2 c = from + d["offset"].get<double>() * along;
        const double halfWidth = 0.5 * d["width"].get<double>();
        walkable.push_back({{"outer", rect(c, along, across, halfWidth, -half - 0.1, half + 0.1)}});
        if (!d.value("exit", false)) continue;
        // The outside, from the layout's outward normal of this exit.
        const std::string name = d.value("name", "");
        for (const auto& e : (*layout)["exits"]) {
          if (e.value("name", "") != name) continue;
          const glm::dvec2 n(e["outward"][0].get<double>(), e["outward"][1].get<double>());
          const double sign = glm::dot(n, across) >= 0 ? 1.0 : -1.0;
          exits.push_back({{"id", name}, {"polygon", rect(c, along, sign * across, halfWidth, half, half + 0.6)}});
        }
      }
    }
    if (exits.empty())
      return core::fail("bsvr demo: {}: no exit door (doors[].exit) to leave by", (buildingDir / "building.json").string());
    return json{{"version", 1},
                {"units", "m"},
                {"levels", json::array({{{"id", 0}, {"walkable", walkable}, {"exits", exits}}})}};
  } catch (const std::exception& e) {
    return core::fail("bsvr demo: {}: {}", (buildingDir / "layout.json").string(), e.what());
  }
}

// What the demo runs with, fixed by --quick; printed at the start so the reductions are visible.
struct DemoSettings {
  // capture
  std::optional<glm::dvec3> start;  // x, y, yaw (rad); unset: the most open spot
  double rgbdHz = 1.0;
  int panoramaWidth = 2048;
  double panoramaEvery = 1.5;
  bool panoramaAtNodes = false;
  bool forwardPassOnly = true;
  double captureSeconds = 0.0;  // 0: no time limit
  mapping::CameraNodOptions nod;  // the capture's default nod
  std::string describe() const {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "capture: the building's own grid as the prior map (exploration skipped), %s, RGB-D at %.1f Hz, "
                  "%d x %d panoramas every %.1f m%s, the camera nodding %.0f-%.0f degrees every %.0f s",
                  captureSeconds > 0 ? ("the first " + std::to_string(static_cast<int>(captureSeconds)) +
                                        " s of the route from a fixed start in the meeting room")
                                           .c_str()
                  : forwardPassOnly ? "the route's forward pass (no reverse pass)"
                                    : "the whole route",
                  rgbdHz, panoramaWidth, panoramaWidth / 2, panoramaEvery, panoramaAtNodes ? " and at every stop" : "",
                  glm::degrees(nod.low), glm::degrees(nod.high), nod.period);
    return buf;
  }
  std::string hashKey() const {
    std::ostringstream s;
    s << (start ? std::to_string(start->x) + "," + std::to_string(start->y) + "," + std::to_string(start->z) : "auto")
      << "|" << rgbdHz << "|" << panoramaWidth << "|" << panoramaEvery << "|" << panoramaAtNodes << "|"
      << forwardPassOnly << "|" << captureSeconds << "|nod " << nod.enabled << "," << nod.low << "," << nod.high << ","
      << nod.period;
    return s.str();
  }
};

DemoSettings settingsFor(bool quick) {
  DemoSettings s;
  if (quick) {
    // The meeting room (six markers on its floor), from its south side facing the door: the camera
    // sees the floor up to the door, the panoramas most of the room's markers.
    s.start = glm::dvec3(4.0, 1.0, glm::radians(90.0));
    s.rgbdHz = 3.0;
    s.panoramaEvery = 1.0;
    s.panoramaAtNodes = true;
    s.forwardPassOnly = false;
    s.captureSeconds = 12.0;
  }
  return s;
}

class Demo {
 public:
  Demo(const DemoArgs& args) : m_args(args), m_settings(settingsFor(args.quick)) {
    m_out = fs::absolute(args.out).lexically_normal();
    m_buildingDir = m_out / "building";
    m_overviewDir = m_out / "overview";
    m_recordingDir = m_out / "recording";
    m_mapDir = m_out / "map";
    m_sceneDir = m_out / "scene";
    m_scenarioDir = m_out / "scenario";
    m_runDir = m_out / "run";
    m_reportDir = m_out / "report";
    m_stampDir = m_out / ".demo";
    m_template = args.scenario ? fs::absolute(*args.scenario)
                               : fs::path(BSVR_SOURCE_DIR) / "assets/scenarios/demo-office.json";
    m_targets = args.building / "targets.json";
    if (!fs::is_directory(args.building)) m_targets = args.building.parent_path() / "targets.json";
  }

  int run();

 private:
  // Runs stage `index` unless its stamp matches `hash` and `outputs` exist.
  core::Status stage(int index, const std::string& name, const std::string& hash, const std::vector<fs::path>& outputs,
                     const std::function<core::Result<StageResult>(StageProgress&)>& work);

  core::Result<StageResult> buildingStage(StageProgress& progress);
  core::Result<StageResult> captureStage(StageProgress& progress);
  core::Result<StageResult> mapStage(StageProgress& progress);
  core::Result<StageResult> polygonizeStage(StageProgress& progress);
  core::Result<StageResult> placeStage(StageProgress& progress);
  core::Result<StageResult> scenarioStage(StageProgress& progress);
  core::Result<StageResult> simulateStage(StageProgress& progress);
  core::Result<StageResult> reportStage(StageProgress& progress);

  const DemoArgs& m_args;
  DemoSettings m_settings;
  fs::path m_out, m_buildingDir, m_overviewDir, m_recordingDir, m_mapDir, m_sceneDir, m_scenarioDir, m_runDir,
      m_reportDir, m_stampDir, m_template, m_targets;
  std::vector<StageRecord> m_records;
  bool m_interrupted = false;
  std::vector<std::string> m_notes;  // what the user should know at the end (fallbacks taken)
};

core::Status Demo::stage(int index, const std::string& name, const std::string& hash,
                         const std::vector<fs::path>& outputs,
                         const std::function<core::Result<StageResult>(StageProgress&)>& work) {
  const fs::path stampPath = m_stampDir / (name + ".json");
  if (!m_args.force) {
    bool present = true;
    for (const fs::path& p : outputs) present = present && fs::exists(p);
    if (present && fs::exists(stampPath)) {
      auto stamp = readJsonFile(stampPath);
      if (stamp && stamp->value("inputs", "") == hash) {
        StageRecord r{name, stamp->value("seconds", 0.0), true, stamp->value("note", "")};
        std::printf("[%d/%d] %-10s reused (inputs unchanged; took %.1f s when made): %s\n", index, kStages,
                    name.c_str(), r.seconds, r.note.c_str());
        std::fflush(stdout);
        m_records.push_back(r);
        return {};
      }
    }
  }
  // The stamp goes first: outputs without a stamp are never taken as done.
  std::error_code ec;
  fs::remove(stampPath, ec);
  std::printf("[%d/%d] %s\n", index, kStages, name.c_str());
  std::fflush(stdout);
  const auto t0 = Clock::now();
  StageProgress progress("[" + std::to_string(index) + "/" + std::to_string(kStages) + "] ");
  core::Result<StageResult> result = core::fail("unset");
  {
    core::CancelOnSignal cancelOnCtrlC(progress);
    result = work(progress);
    m_interrupted = progress.cancelled() && !result;
  }
  if (!result) return result.error();
  const double seconds = secondsSince(t0);
  fs::create_directories(m_stampDir, ec);
  json stamp = {{"stage", name}, {"inputs", hash}, {"seconds", seconds}, {"note", result->note}};
  if (core::Status s = writeTextFile(stampPath, stamp.dump(2) + "\n"); !s) return s;
  std::printf("[%d/%d] %-10s %.1f s: %s\n", index, kStages, name.c_str(), seconds, result->note.c_str());
  std::fflush(stdout);
  m_records.push_back({name, seconds, false, result->note});
  return {};
}

// --- 1 building ---
core::Result<StageResult> Demo::buildingStage(StageProgress& progress) {
  auto size = parseSize(m_args.size, "--size");
  if (!size) return size.error();
  const auto [w, h] = *size;
  const float aspect = static_cast<float>(w) / static_cast<float>(h);
  auto buildingTmp = partialFor(m_buildingDir);
  if (!buildingTmp) return buildingTmp.error();
  auto overviewTmp = partialFor(m_overviewDir);
  if (!overviewTmp) return overviewTmp.error();

  auto desc = building::readDescription(m_args.building);
  if (!desc) return desc.error();
  auto generated = building::generate(*desc, {}, progress);
  if (!generated) return generated.error();
  if (core::Status s = building::writeGenerated(*generated, *buildingTmp, progress); !s) return s.error();
  if (core::Status s = building::writeSampleModels(*buildingTmp / "models"); !s) return s.error();
  if (progress.cancelled()) return core::fail("bsvr demo: building: cancelled");

  auto scene = loadScene(*buildingTmp);
  if (!scene) return scene.error();
  auto offscreen = createOffscreenRenderer(w, h);
  if (!offscreen) return core::fail("bsvr demo: {}", offscreen.message());
  render::Renderer& renderer = *offscreen->renderer;
  auto uploaded = uploadScene(renderer, *scene);
  if (!uploaded) return uploaded.error();
  auto caps = renderer.upload(wallCaps(generated->grid, static_cast<float>(generated->boundsMax.z) + 0.01f));
  if (!caps) return core::fail("bsvr demo: {}", caps.message());

  struct View {
    std::string name;
    render::Camera camera;
    bool plan = false;
  };
  std::vector<View> views;
  views.push_back({"top", render::Camera::topDown(scene->lo, scene->hi, aspect), true});
  views.push_back({"bird", render::Camera::lookAtBox(scene->lo, scene->hi, glm::vec3(0.7f, 1.0f, -1.1f), aspect, 45.0f)});
  views.push_back({"bird_south", render::Camera::lookAtBox(scene->lo, scene->hi, glm::vec3(-0.6f, -1.0f, -1.1f), aspect, 45.0f)});
  // One eye-level view per room: from near one corner towards the opposite one.
  for (const building::RoomInfo& room : generated->rooms) {
    const glm::dvec2 span = room.max - room.min;
    const glm::dvec2 inset = glm::min(glm::dvec2(0.45), 0.25 * span);
    render::Camera c;
    c.eye = glm::vec3(glm::vec2(room.min + inset), 1.6f);
    c.target = glm::vec3(glm::vec2(room.max - inset), 1.1f);
    c.fovYDegrees = 70.0f;
    c.nearPlane = 0.05f;
    c.farPlane = 100.0f;
    views.push_back({"room_" + room.name, c});
  }
  progress.begin("building: overview images", views.size() + 2);
  for (const View& v : views) {
    if (progress.cancelled()) return core::fail("bsvr demo: building: cancelled");
    renderer.beginFrame(v.camera, glm::vec4(0.18f, 0.19f, 0.21f, 1.0f));
    drawScene(renderer, *uploaded, 2.0f);
    if (v.plan) renderer.draw(*caps);
    renderer.endFrame();
    if (core::Status s = io::writePng(renderer.readPixels(), *overviewTmp / (v.name + ".png")); !s) return s.error();
    progress.step();
  }
  if (core::Status s = io::writePng(gridImage(generated->grid), *overviewTmp / "grid.png"); !s) return s.error();
  progress.step();
  // The paper's data-collection route on the ideal grid (figures 3-5), as `bsvr route` draws it.
  mapping::RouteOptions routeOptions;
  core::SilentProgress routeProgress;
  auto graph = mapping::buildRouteGraph(generated->grid, routeOptions, routeProgress);
  if (!graph) return graph.error();
  auto route = mapping::planRoute(*graph, generated->grid, std::nullopt, routeOptions);
  if (!route) return route.error();
  if (core::Status s = io::writePng(mapping::drawRoute(generated->grid, *graph, *route), *overviewTmp / "route.png"); !s)
    return s.error();
  progress.end();
  if (core::Status s = commitDir(*buildingTmp, m_buildingDir); !s) return s.error();
  if (core::Status s = commitDir(*overviewTmp, m_overviewDir); !s) return s.error();
  char note[256];
  std::snprintf(note, sizeof note, "%zu rooms, %zu markers, %zu overview images, route %.0f m", generated->rooms.size(),
                generated->markers.size(), views.size() + 2, route->length);
  return StageResult{note};
}

// --- 2 capture ---
core::Result<StageResult> Demo::captureStage(StageProgress& progress) {
  auto tmp = partialFor(m_recordingDir);
  if (!tmp) return tmp.error();
  // The capture writes straight into its folder, which must be empty.
  if (core::Status s = removeAll(*tmp); !s) return s.error();
  sim::SimOptions simOptions;
  simOptions.seed = 1;
  simOptions.panoramaWidth = m_settings.panoramaWidth;
  if (m_settings.start) simOptions.start = sim::StartPose{m_settings.start->x, m_settings.start->y, m_settings.start->z};
  auto robot = sim::SimulatedRobot::create(simOptions, m_buildingDir);
  if (!robot) return robot.error();
  mapping::CaptureOptions options;
  options.seed = 1;
  options.initialPose = *(*robot)->truePose();
  options.rgbdHz = m_settings.rgbdHz;
  options.panoramaEveryMetres = m_settings.panoramaEvery;
  options.panoramaAtNodes = m_settings.panoramaAtNodes;
  options.captureTimeLimit = m_settings.captureSeconds;
  options.nod = m_settings.nod;
  options.software = std::string("bsvr ") + BSVR_VERSION + " (demo)";
  auto grid = io::readMapYaml(m_buildingDir / "grid.yaml");
  if (!grid) return grid.error();
  options.priorMap = std::move(*grid);

  // The forward pass ends at the route's reverse_from stop (route.json is written before driving).
  std::optional<std::size_t> reverseFrom;
  bool stoppedAtReverse = false;
  if (m_settings.forwardPassOnly)
    progress.hook = [&](StageProgress& p) {
      if (p.task() != "capture: following the route") return;
      if (!reverseFrom) {
        auto route = readJsonFile(*tmp / "route.json");
        reverseFrom = route ? route->value("reverse_from", std::size_t{0}) : std::size_t{0};
      }
      if (*reverseFrom > 0 && p.done() >= *reverseFrom && !stoppedAtReverse && !p.cancelled()) {
        stoppedAtReverse = true;
        p.cancel();
      }
    };
  auto summary = mapping::runCapture(**robot, options, *tmp, progress);
  progress.hook = nullptr;
  if (!summary) return summary.error();
  if (progress.cancelled() && !stoppedAtReverse) return core::fail("bsvr demo: capture: cancelled");
  if (summary->rgbdFrames == 0 || summary->panoramas == 0)
    return core::fail("bsvr demo: capture: {} holds {} RGB-D frames and {} panoramas; nothing to map", tmp->string(),
                      summary->rgbdFrames, summary->panoramas);
  if (core::Status s = commitDir(*tmp, m_recordingDir); !s) return s.error();
  char note[384];
  std::snprintf(note, sizeof note,
                "%.0f m of a %.0f m route (%zu stops), %.0f s driven, %zu RGB-D frames, %zu panoramas; localisation "
                "RMS %.3f m / %.2f deg",
                summary->capturedDistance, summary->routeLength, summary->routeNodes, summary->captureSeconds,
                summary->rgbdFrames, summary->panoramas, summary->localization.rmsPosition,
                summary->localization.rmsYawDeg);
  return StageResult{note};
}

// --- 3 map (a background MapJob, polled for the bar) ---
core::Result<StageResult> Demo::mapStage(StageProgress& progress) {
  auto tmp = partialFor(m_mapDir);
  if (!tmp) return tmp.error();
  mapping::MapOptions options;
  auto job = mapping::MapJob::start(m_recordingDir, *tmp, options);
  std::string shown;
  while (true) {
    const mapping::MapJobStatus s = job->status();
    if (progress.cancelled()) job->cancel();
    if (!s.stage.empty() && s.stage != shown) {
      shown = s.stage;
      progress.begin("map: " + shown, s.total);
    }
    if (!shown.empty()) progress.set(s.done);
    if (s.finished) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!shown.empty()) progress.end();
  auto report = job->wait();
  if (!report) return report.error();
  if (progress.cancelled()) return core::fail("bsvr demo: map: cancelled");
  if (report->points == 0) return core::fail("bsvr demo: map: {}: the cloud has no points", tmp->string());
  if (core::Status s = commitDir(*tmp, m_mapDir); !s) return s.error();
  char note[256];
  std::snprintf(note, sizeof note, "%zu of %zu frames used, %zu keyframes, %zu points%s", report->used, report->frames,
                report->keyframes, report->points,
                report->ateRmse ? (", ATE " + std::to_string(*report->ateRmse).substr(0, 6) + " m").c_str() : "");
  return StageResult{note};
}

// --- 4 polygonize (into the map bundle, where the scene and the crowd look for polygons.glb) ---
core::Result<StageResult> Demo::polygonizeStage(StageProgress& progress) {
  const fs::path tmp = m_mapDir / ".polygons.partial";
  if (core::Status s = removeAll(tmp); !s) return s.error();
  auto cloud = io::readPly(m_mapDir / "cloud.ply");
  if (!cloud) return cloud.error();
  mapping::PolygonOptions options;  // the values `bsvr polygonize` defaults to
  options.voxelSize = 0.05;
  options.cellSize = 0.02;
  options.inlierDistance = 0.04;
  options.minPlanePoints = 2000;
  options.residualVoxelSize = 0.05;
  options.texelSize = 0.01;
  options.maxTextureSize = 2048;
  options.texture = true;
  auto map = mapping::polygonize(*cloud, options, progress);
  if (!map) return map.error();
  if (progress.cancelled()) return core::fail("bsvr demo: polygonize: cancelled");
  std::error_code mkdirError;
  fs::create_directories(tmp, mkdirError);
  if (mkdirError) return core::fail("bsvr demo: cannot create {}: {}", tmp.string(), mkdirError.message());
  if (core::Status s = mapping::writePolygonMap(*map, tmp); !s) return s.error();
  const json summary = json::parse(mapping::toJson(*map));
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(tmp, ec)) {
    const fs::path to = m_mapDir / entry.path().filename();
    fs::remove_all(to, ec);
    fs::rename(entry.path(), to, ec);
    if (ec) return core::fail("bsvr demo: cannot move {} to {}: {}", entry.path().string(), to.string(), ec.message());
  }
  fs::remove_all(tmp, ec);
  if (!fs::exists(m_mapDir / "polygons.glb"))
    return core::fail("bsvr demo: polygonize: {} was not written", (m_mapDir / "polygons.glb").string());
  std::string note = "polygons.glb, polygons.json, residual.ply";
  if (summary.contains("planes")) note = std::to_string(summary["planes"].get<std::size_t>()) + " planes; " + note;
  return StageResult{note};
}

// --- 5 place: markers found in the panoramas, chairs and tables put there ---
core::Result<StageResult> Demo::placeStage(StageProgress& progress) {
  auto targets = scene::readTargets(m_targets);
  if (!targets) return targets.error();
  auto tmp = partialFor(m_sceneDir);
  if (!tmp) return tmp.error();
  mapping::MarkerMapOptions options;
  if (!targets->dictionary.empty()) options.detector.dictionary = targets->dictionary;
  if (targets->markerSizeM) options.detector.markerSize = *targets->markerSizeM;
  auto found = mapping::mapMarkers(m_mapDir, m_recordingDir, options, progress);
  if (!found) return found.error();
  if (progress.cancelled()) return core::fail("bsvr demo: place: cancelled");

  std::vector<scene::DetectedMarker> detected;
  for (const mapping::MarkerEstimate& m : found->markers)
    detected.push_back({m.id, m.worldFromMarker, m.source, static_cast<int>(m.observations)});
  scene::PlacementReport report;
  auto placed = scene::placeTargets(m_mapDir, detected, *targets, report);
  if (!placed) return placed.error();
  // A marker seen through a doorway may lie beyond what the map covers; the simulation has no walls
  // or floor polygons there (and its fire model refuses items outside the map), so it is not placed.
  std::vector<std::string> outside;
  {
    auto polygons = io::readGltf(m_mapDir / "polygons.glb");
    if (!polygons) return polygons.error();
    glm::vec3 lo, hi;
    if (polygons->flatten().bounds(lo, hi)) {
      const double pad = 0.4;  // the simulation's fire model allows 0.5 m
      std::vector<scene::PlacedTarget> kept;
      for (scene::PlacedTarget& t : placed->targets) {
        const glm::dvec3 p = t.pose.translation();
        if (p.x < lo.x - pad || p.y < lo.y - pad || p.x > hi.x + pad || p.y > hi.y + pad) {
          char line[256];
          std::snprintf(line, sizeof line, "%s (marker %d) at (%.2f, %.2f) lies outside the map (x %.2f..%.2f, y %.2f..%.2f)",
                        t.id.c_str(), t.marker, p.x, p.y, lo.x, hi.x, lo.y, hi.y);
          outside.push_back(line);
          std::fprintf(stderr, "warning: %s: not placed\n", line);
        } else {
          kept.push_back(std::move(t));
        }
      }
      placed->targets = std::move(kept);
    }
  }
  if (placed->targets.empty())
    return core::fail("bsvr demo: place: none of the markers of {} was found inside the map ({} panoramas searched)",
                      m_targets.string(), found->panoramas);
  if (core::Status s = scene::writeScene(*placed, *tmp / "scene.json"); !s) return s.error();

  // Against the building's truth: how many markers, in how many rooms, and how well placed.
  auto truth = mapping::readMarkersJson(m_buildingDir / "markers.json");
  if (!truth) return truth.error();
  const std::vector<int> visible =
      mapping::visibleMarkerIds(*truth, found->panoramaCameras, options.maxRange, m_buildingDir / "grid.yaml");
  const mapping::MarkerEvaluation ev = mapping::evaluateMarkers(found->markers, *truth, visible);
  auto layout = readJsonFile(m_buildingDir / "layout.json");
  if (!layout) return layout.error();
  std::set<std::string> roomsWith, roomsFound;
  json perMarker = json::array();
  for (const mapping::MarkerErrorEntry& e : ev.entries) {
    std::string roomName;
    for (const mapping::MarkerTruth3D& t : *truth)
      if (t.id == e.id)
        for (const auto& r : (*layout)["rooms"]) {
          const auto lo = r["min"], hi = r["max"];
          if (t.position.x >= lo[0].get<double>() && t.position.x <= hi[0].get<double>() &&
              t.position.y >= lo[1].get<double>() && t.position.y <= hi[1].get<double>())
            roomName = r["name"].get<std::string>();
        }
    roomsWith.insert(roomName);
    if (e.found) roomsFound.insert(roomName);
    json m = {{"id", e.id}, {"room", roomName}, {"found", e.found}, {"visible", e.visible}};
    if (e.found) m["position_error_m"] = e.positionError, m["yaw_error_deg"] = e.yawErrorDeg;
    perMarker.push_back(m);
  }
  json evaluation = {{"total", ev.total},       {"found", ev.found},
                     {"visible", ev.visible},   {"found_visible", ev.foundVisible},
                     {"rms_position_m", ev.rmsPosition}, {"max_position_m", ev.maxPosition},
                     {"rms_yaw_deg", ev.rmsYawDeg}, {"rooms_with_markers", roomsWith.size()},
                     {"rooms_with_markers_found", roomsFound.size()}, {"markers", perMarker},
                     {"panoramas", found->panoramas}, {"panoramas_with_markers", found->panoramasWithMarkers},
                     {"not_detected", report.notDetected}, {"unknown_ids", report.unknownIds},
                     {"placed", placed->targets.size()}, {"outside_the_map", outside}};
  if (core::Status s = writeTextFile(*tmp / "markers.json", evaluation.dump(2) + "\n"); !s) return s.error();
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (core::Status s = commitDir(*tmp, m_sceneDir); !s) return s.error();
  char note[384];
  std::snprintf(note, sizeof note,
                "%zu targets placed%s; markers found %zu of %zu (%zu of the %zu within %.0f m of a panorama), in %zu of "
                "%zu rooms; position error RMS %.3f m",
                placed->targets.size(),
                outside.empty() ? "" : (" (" + std::to_string(outside.size()) + " outside the map left out)").c_str(),
                ev.found, ev.total, ev.foundVisible, ev.visible, options.maxRange, roomsFound.size(),
                roomsWith.size(), ev.rmsPosition);
  return StageResult{note};
}

// --- 6 scenario: the template resolved against the outputs ---
core::Result<StageResult> Demo::scenarioStage(StageProgress& progress) {
  progress.begin("scenario: resolving the template", 1);
  auto tpl = readJsonFile(m_template);
  if (!tpl) return tpl.error();
  json demo = tpl->contains("demo") ? (*tpl)["demo"] : json::object();
  tpl->erase("demo");
  if (m_args.quick && demo.contains("quick"))
    for (const auto& [key, value] : demo["quick"].items()) (*tpl)[key] = value;

  const std::string demoRel = fs::relative(m_out, m_scenarioDir).generic_string();
  const std::string assets = (fs::path(BSVR_SOURCE_DIR) / "assets").lexically_normal().generic_string();
  const std::string data = fs::absolute(externalDataDir()).lexically_normal().generic_string();
  std::function<void(json&)> substitute = [&](json& j) {
    if (j.is_string()) {
      std::string s = j.get<std::string>();
      for (const auto& [key, value] : {std::pair<std::string, std::string>{"${demo}", demoRel}, {"${assets}", assets},
                                       {"${data}", data}})
        for (std::size_t at; (at = s.find(key)) != std::string::npos;) s.replace(at, key.size(), value);
      j = s;
    } else if (j.is_array() || j.is_object()) {
      for (auto& child : j) substitute(child);
    }
  };
  substitute(*tpl);

  std::optional<json> floorplan;
  if (tpl->contains("floorplan") && (*tpl)["floorplan"] == "${building_floorplan}") {
    auto plan = buildingFloorPlan(m_buildingDir);
    if (!plan) return plan.error();
    floorplan = std::move(*plan);
    (*tpl)["floorplan"] = "floorplan.json";
  }
  // An earthquake record that is not there: the template's synthetic stand-in, said out loud.
  std::string earthquake;
  if (tpl->contains("hazards"))
    for (auto& h : (*tpl)["hazards"]) {
      if (h.value("type", "") != "earthquake") continue;
      if (h.contains("record")) {
        fs::path rec = h["record"].get<std::string>();
        if (rec.is_relative()) rec = m_scenarioDir / rec;
        if (!fs::exists(rec)) {
          if (!demo.contains("without_record"))
            return core::fail("bsvr demo: {}: the earthquake record {} is missing and the template has no "
                              "demo.without_record",
                              m_template.string(), rec.string());
          const json stand = demo["without_record"];
          m_notes.push_back("the earthquake record " + rec.string() +
                            " is missing (set BSVR_EXTERNAL_DATA): the drill shakes with the template's synthetic "
                            "motion " + stand.value("synthetic", json::object()).dump() + " instead");
          h = stand;
          earthquake = "synthetic " + h["synthetic"].value("kind", "") + " (no record)";
        } else {
          earthquake = rec.filename().string() +
                       (h.contains("scale_to_pga_g") ? " scaled to " + h["scale_to_pga_g"].dump() + " g" : "");
        }
      } else if (h.contains("synthetic")) {
        earthquake = "synthetic " + h["synthetic"].value("kind", "");
      }
    }

  auto tmp = partialFor(m_scenarioDir);
  if (!tmp) return tmp.error();
  const std::string header = "// Written by `bsvr demo` from " + m_template.string() + "; edit the template, not this file.\n";
  if (core::Status s = writeTextFile(*tmp / "scenario.json", header + tpl->dump(2) + "\n"); !s) return s.error();
  if (floorplan)
    if (core::Status s = writeTextFile(*tmp / "floorplan.json", floorplan->dump(1) + "\n"); !s) return s.error();
  if (core::Status s = commitDir(*tmp, m_scenarioDir); !s) return s.error();
  // Parsed now, so that a broken template fails here, naming the field, and not in the simulation.
  auto parsed = scenario::readScenario(m_scenarioDir / "scenario.json");
  if (!parsed) {
    (void)removeAll(m_scenarioDir);
    return core::fail("bsvr demo: the template {} resolves to a bad scenario: {}", m_template.string(), parsed.message());
  }
  progress.end();
  std::size_t people = 0;
  for (const auto& a : parsed->agents) people += a.count + a.positions.size();
  const std::size_t exitCount = floorplan ? (*floorplan)["levels"][0]["exits"].size() : parsed->exits.size();
  char note[384];
  std::snprintf(note, sizeof note, "%zu people in %zu groups, %zu exits, %zu fires, %zu sirens, %zu signs, %s, %.0f s",
                people, parsed->agents.size(), exitCount, parsed->fires.size(), parsed->sirens.size(),
                parsed->signs.size(), earthquake.empty() ? "no earthquake" : earthquake.c_str(), parsed->durationS);
  return StageResult{note};
}

// --- 7 simulate, and pictures of the drill ---
core::Result<StageResult> Demo::simulateStage(StageProgress& progress) {
  auto sc = scenario::readScenario(m_scenarioDir / "scenario.json");
  if (!sc) return sc.error();
  fs::path tmp = m_runDir;
  tmp += ".partial";
  if (core::Status s = removeAll(tmp); !s) return s.error();
  scenario::SimulateOptions options;
  auto summary = scenario::simulate(*sc, tmp, options, progress);
  if (!summary) return summary.error();
  if (!summary->completed || progress.cancelled()) {
    (void)removeAll(tmp);
    return core::fail("bsvr demo: simulate: cancelled");
  }
  for (const std::string& w : summary->warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  auto written = readJsonFile(tmp / "summary.json");
  if (!written) return written.error();

  // Pictures of the drill: bird's-eye views at a few moments (people coloured by state).
  const fs::path pictures = tmp / "pictures";
  fs::create_directories(pictures);
  const std::vector<double> moments = {0.25 * sc->durationS, 0.5 * sc->durationS, sc->durationS};
  auto offscreen = createOffscreenRenderer(1280, 960);
  if (!offscreen) return core::fail("bsvr demo: {}", offscreen.message());
  progress.begin("simulate: drill pictures", moments.size());
  for (double t : moments) {
    auto content = loadScene(tmp, t);
    if (!content) return content.error();
    render::Renderer& renderer = *offscreen->renderer;
    auto uploaded = uploadScene(renderer, *content);
    if (!uploaded) return uploaded.error();
    renderer.beginFrame(render::Camera::lookAtBox(content->lo, content->hi, glm::vec3(0.5f, 0.9f, -1.3f), 4.0f / 3.0f, 45.0f),
                        glm::vec4(0.18f, 0.19f, 0.21f, 1.0f));
    drawScene(renderer, *uploaded, 2.0f);
    renderer.endFrame();
    char name[64];
    std::snprintf(name, sizeof name, "drill_t%03d.png", static_cast<int>(std::lround(t)));
    if (core::Status s = io::writePng(renderer.readPixels(), pictures / name); !s) return s.error();
    progress.step();
  }
  progress.end();
  if (core::Status s = commitDir(tmp, m_runDir); !s) return s.error();

  const json& ev = (*written)["evacuation"];
  std::size_t slid = 0, toppled = 0, burnt = 0;
  for (const auto& t : summary->targets) slid += t.slid, toppled += t.toppled, burnt += t.burnt;
  char note[512];
  std::snprintf(note, sizeof note,
                "%.0f s simulated in %.1f s; people %d, out %d%s; targets %zu (%zu slid, %zu toppled, %zu burnt); PGA "
                "%.2f g",
                summary->simulatedS, summary->wallS, ev.value("people", 0), ev.value("evacuated", 0),
                ev.contains("evacuation_time_s") && ev["evacuation_time_s"].is_number()
                    ? (", all out at " + std::to_string(static_cast<int>(ev["evacuation_time_s"].get<double>())) + " s").c_str()
                    : "",
                summary->targets.size(), slid, toppled, burnt, summary->pgaMps2 / 9.80665);
  return StageResult{note};
}

// --- 8 report ---
core::Result<StageResult> Demo::reportStage(StageProgress& progress) {
  progress.begin("report: plots and report.html", 2);
  auto data = report::loadRunFolder(m_runDir);
  if (!data) return data.error();
  progress.step();
  auto tmp = partialFor(m_reportDir);
  if (!tmp) return tmp.error();
  auto files = report::writeReport(*data, *tmp);
  if (!files) return files.error();
  progress.end();
  if (core::Status s = commitDir(*tmp, m_reportDir); !s) return s.error();
  const report::KeyNumbers k = report::keyNumbers(*data);
  char note[384];
  std::snprintf(note, sizeof note, "report.html, summary.json and %zu plots; %d of %d out%s", files->images.size(), k.out,
                k.people,
                k.evacuationTimeS ? (", evacuation time " + std::to_string(static_cast<int>(*k.evacuationTimeS)) + " s").c_str()
                                  : "");
  return StageResult{note};
}

int Demo::run() {
  const auto t0 = Clock::now();
  std::printf("bsvr demo%s: %s -> %s\n", m_args.quick ? " --quick" : "", m_args.building.string().c_str(),
              m_out.string().c_str());
  std::printf("  %s\n", m_settings.describe().c_str());
  std::printf("  why: the full capture (exploration, then the whole route at 30 Hz RGB-D with 4096 panoramas) takes "
              "most of an hour on a small machine; these settings keep the map and the markers%s\n",
              m_args.quick ? " of one room (CI)" : " of every room");
  std::printf("  scenario template: %s%s\n", m_template.string().c_str(), m_args.quick ? " (its \"quick\" part)" : "");
  std::fflush(stdout);
  std::error_code ec;
  fs::create_directories(m_out, ec);
  if (ec) return error("bsvr demo: cannot create " + m_out.string() + ": " + ec.message());
  if (!fs::exists(m_targets)) return error("bsvr demo: " + m_targets.string() + ": no targets.json next to the building");

  // Each stage's hash chains the one before it, so a change upstream redoes everything after it.
  InputHash h;
  h.add(BSVR_VERSION).addFile(fs::is_directory(m_args.building) ? m_args.building / "building.json" : m_args.building);
  const std::string hBuilding = InputHash(h).add(m_args.size).hex();
  const std::string hCapture = InputHash().add(hBuilding).add(m_settings.hashKey()).hex();
  const std::string hMap = InputHash().add(hCapture).add("map defaults").hex();
  const std::string hPolygons = InputHash().add(hMap).add("polygonize defaults").hex();
  InputHash hp;
  hp.add(hPolygons).addFile(m_targets);
  if (auto t = scene::readTargets(m_targets))
    for (const auto& spec : t->targets) hp.addFile(spec.model);
  const std::string hPlace = hp.hex();
  InputHash hs;
  hs.add(hPlace).add(m_args.quick ? "quick" : "full").addFile(m_template).add(externalDataDir().string());
  hs.addFile(externalDataDir() / "ground-motion/elcentro-1940-ns.txt");
  for (const char* script : {"office_worker.lua", "visitor.lua", "waiting_colleague.lua", "staff_guide.lua"})
    hs.addFile(fs::path(BSVR_SOURCE_DIR) / "assets/scripts" / script);
  const std::string hScenario = hs.hex();
  const std::string hSimulate = InputHash().add(hScenario).add("simulate defaults").hex();
  const std::string hReport = InputHash().add(hSimulate).add("report defaults").hex();

  using Work = std::function<core::Result<StageResult>(StageProgress&)>;
  struct Step {
    std::string name, hash;
    std::vector<fs::path> outputs;
    Work work;
  };
  const std::vector<Step> steps = {
      {"building", hBuilding, {m_buildingDir / "layout.json", m_overviewDir / "top.png"},
       [this](StageProgress& p) { return buildingStage(p); }},
      {"capture", hCapture, {m_recordingDir / "rgb.txt"}, [this](StageProgress& p) { return captureStage(p); }},
      {"map", hMap, {m_mapDir / "cloud.ply"}, [this](StageProgress& p) { return mapStage(p); }},
      {"polygonize", hPolygons, {m_mapDir / "polygons.glb"}, [this](StageProgress& p) { return polygonizeStage(p); }},
      {"place", hPlace, {m_sceneDir / "scene.json"}, [this](StageProgress& p) { return placeStage(p); }},
      {"scenario", hScenario, {m_scenarioDir / "scenario.json"}, [this](StageProgress& p) { return scenarioStage(p); }},
      {"simulate", hSimulate, {m_runDir / "summary.json"}, [this](StageProgress& p) { return simulateStage(p); }},
      {"report", hReport, {m_reportDir / "report.html"}, [this](StageProgress& p) { return reportStage(p); }},
  };
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const Step& s = steps[i];
    if (core::Status st = stage(static_cast<int>(i + 1), s.name, s.hash, s.outputs, s.work); !st) {
      if (m_interrupted) {
        // The stage's NAME.partial folders: never taken as done, and not left lying around.
        std::error_code rmError;
        for (const auto& e : fs::directory_iterator(m_out, rmError))
          if (e.path().extension() == ".partial") fs::remove_all(e.path(), rmError);
        fs::remove_all(m_mapDir / ".polygons.partial", rmError);
        std::fprintf(stderr,
                     "bsvr demo: interrupted during '%s'; its partial output was removed. Run the same command again "
                     "to go on from this stage.\n",
                     s.name.c_str());
        return 1;
      }
      return error(st.message() + "\nbsvr demo: stage '" + s.name + "' failed; the stages before it are kept.");
    }
    if (s.name == m_args.until) {
      std::printf("bsvr demo: stopped after '%s' (--until)\n", s.name.c_str());
      break;
    }
  }

  std::printf("\nbsvr demo: done in %.1f s\n", secondsSince(t0));
  double made = 0.0;
  for (const StageRecord& r : m_records) {
    std::printf("  %-10s %7.1f s%s\n", r.name.c_str(), r.seconds, r.reused ? "  (reused)" : "");
    if (!r.reused) made += r.seconds;
  }
  std::printf("  %-10s %7.1f s of stage work this run\n", "total", made);
  for (const std::string& n : m_notes) std::printf("note: %s\n", n.c_str());
  // Only what this run has (--until stops early).
  const auto line = [](const fs::path& f, const std::string& what, const std::string& shown = "") {
    if (fs::exists(f)) std::printf("  %-48s %s\n", (shown.empty() ? f.string() : shown).c_str(), what.c_str());
  };
  std::printf("\nWhat to open:\n");
  line(m_reportDir / "report.html", "the drill's report (evacuation curve, density, exits, objects; a browser)");
  line(m_runDir / "pictures", "the drill at three moments", (m_runDir / "pictures/drill_t*.png").string());
  line(m_overviewDir, "the sample building: top, bird's-eye, per room, grid, route",
       (m_overviewDir / "*.png").string());
  line(m_recordingDir / "route.png", "the route the robot drove");
  std::printf("Where everything is:\n");
  line(m_buildingDir, "ground truth (truth.glb, grid, markers.json, layout.json, models/)");
  line(m_recordingDir, "the robot's recording (RGB-D, scans, panoramas, poses)");
  line(m_mapDir, "the map bundle (cloud.ply, polygons.glb, trajectory.txt)");
  line(m_sceneDir / "scene.json", "the placed chairs and tables");
  line(m_sceneDir / "markers.json", "the markers found, scored against the building's markers.json");
  line(m_scenarioDir / "scenario.json", "the drill, resolved from " + m_template.string());
  line(m_runDir, "the run: summary.json, trajectories.csv, targets.csv, rooms.csv, ...");
  line(m_reportDir, "the report's summary.json and plots");
  if (fs::exists(m_runDir / "summary.json"))
    std::printf("Look around: bsvr view %s    a moment of the drill: bsvr render %s --time 60 --out t60.png\n",
                m_mapDir.string().c_str(), m_runDir.string().c_str());
  return 0;
}

}  // namespace

int runDemo(const DemoArgs& args) {
  Demo demo(args);
  return demo.run();
}

}  // namespace bsvr::app
