// bench_crowd (issue 7): milliseconds per simulation step (dt = 0.05 s) for 1k, 2k, 5k and 10k agents,
// bsvr's crowd (collision-free speed model on floor fields, 2 threads) against DetourCrowd (Debian
// librecast-dev, single-threaded) on the same Recast navmesh with the same agents, in one run.
//
// Scenes: (1) the sample office (assets/buildings/office, truth mesh), laid out as a campus of 6 x 6
// copies so that no copy holds more than 300 agents (about 1.5 persons/m² of its ~200 m²); agents
// fill the first ceil(N / 300) copies. (2) A 100 m x 100 m open floor with 0.6 m pillars on a 10 m
// grid and a 4 m exit in the middle of each side.
// Both models get one navmesh build of the scene: DetourCrowd walks the one eroded by the agent
// radius (0.2 m); bsvr's floor plan comes from the same geometry built with radius 0
// (floorPlanFromNavMesh), because its model keeps the radius from the walls itself. Every office copy
// is one bsvr level (the copies are not connected), so each floor field covers one building.
// Fairness (see ../shared/PEERS.md): every DetourCrowd agent is given its full corridor (Detour findPath
// to the exit bsvr picks for it, nearest by path) before timing, since the crowd's path queue serves only
// a few requests per update and partial paths would look faster. Same desired speed (1.34 m/s),
// radius, dt and start positions. Timing: median over 20 steps after 3 warm-up steps.
//
// Run: build-dir/bench/bench_crowd [--quick] (quick: 1k and 2k only).
#include <recastnavigation/DetourAlloc.h>
#include <recastnavigation/DetourCommon.h>
#include <recastnavigation/DetourCrowd.h>
#include <recastnavigation/DetourNavMesh.h>
#include <recastnavigation/DetourNavMeshQuery.h>

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/crowd/Crowd.h"
#include "bsvr/crowd/FloorField.h"
#include "bsvr/crowd/NavMesh.h"

using namespace bsvr;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

[[noreturn]] void die(const std::string& what) {
  std::fprintf(stderr, "bench_crowd: %s\n", what.c_str());
  std::exit(1);
}

template <class T>
T check(core::Result<T> r, const char* what) {
  if (!r.ok()) die(fmt::format("{}: {}", what, r.message()));
  return std::move(r).value();
}

void addFloor(core::Mesh& m, double x0, double y0, double x1, double y1) {
  const auto b = static_cast<std::uint32_t>(m.positions.size());
  m.positions.insert(m.positions.end(),
                     {glm::vec3(x0, y0, 0), glm::vec3(x1, y0, 0), glm::vec3(x1, y1, 0), glm::vec3(x0, y1, 0)});
  m.indices.insert(m.indices.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
}
void addBox(core::Mesh& m, glm::dvec2 lo, glm::dvec2 hi, double z1) {
  const auto b = static_cast<std::uint32_t>(m.positions.size());
  for (double z : {0.0, z1})
    m.positions.insert(m.positions.end(), {glm::vec3(lo.x, lo.y, z), glm::vec3(hi.x, lo.y, z),
                                           glm::vec3(hi.x, hi.y, z), glm::vec3(lo.x, hi.y, z)});
  const std::uint32_t f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                  {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  for (const auto& t : f) m.indices.insert(m.indices.end(), {b + t[0], b + t[1], b + t[2]});
}

// Radius 0 for bsvr's floor plan; the build box stops at 2 m so that the tops of walls (walkable
// strips without erosion) do not become a level of their own.
crowd::NavMeshOptions unerodedOptions(const core::Mesh& m) {
  glm::vec3 lo, hi;
  m.bounds(lo, hi);
  crowd::NavMeshOptions o;
  o.agentRadius = 0.0;
  o.boundsMin = glm::dvec3(lo.x, lo.y, -0.5);
  o.boundsMax = glm::dvec3(hi.x, hi.y, 2.0);
  return o;
}

struct Scene {
  std::string name;
  crowd::NavMesh detourMesh;            // eroded by the agent radius
  std::shared_ptr<crowd::FloorField> field;
  // Where agents may start: per group (office copy / the open floor) a level id and sampling boxes.
  struct Group {
    int level = 0;
    std::vector<std::pair<glm::dvec2, glm::dvec2>> boxes;
  };
  std::vector<Group> groups;
  int perGroupMax = 1 << 30;
  double buildNavSeconds = 0, buildFieldSeconds = 0;
};

// The office campus: 6 x 6 copies of the truth mesh, 22 m x 14 m apart.
Scene officeCampus() {
  Scene s;
  s.name = "office x36";
  auto desc = check(building::readDescription(std::string(BSVR_SOURCE_DIR) + "/assets/buildings/office"), "office");
  core::SilentProgress progress;
  auto b = check(building::generate(desc, building::GenerateOptions{}, progress), "generate");
  const core::Mesh one = b.truth.flatten();
  core::Mesh campus;
  campus.name = "office-campus";
  const int nx = 6, ny = 6;
  const glm::dvec2 pitch(22.0, 14.0);
  std::vector<glm::dvec2> offsets;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) offsets.emplace_back(i * pitch.x, j * pitch.y);
  for (const glm::dvec2& o : offsets) {
    glm::mat4 t(1.0f);
    t[3] = glm::vec4(static_cast<float>(o.x), static_cast<float>(o.y), 0.0f, 1.0f);
    campus.append(one, t);
  }
  auto t0 = Clock::now();
  s.detourMesh = check(crowd::buildNavMesh(campus), "navmesh r=0.2");
  auto planMesh = check(crowd::buildNavMesh(campus, unerodedOptions(campus)), "navmesh r=0");
  s.buildNavSeconds = seconds(t0);
  // One level per copy: its regions (a closed building is one region) and its two exits.
  const auto levels = planMesh.walkableLevels();
  if (levels.size() != 1) die("office campus: expected one height level");
  crowd::FloorPlan plan;
  plan.name = "office-campus";
  for (std::size_t c = 0; c < offsets.size(); ++c) {
    const glm::dvec2 o = offsets[c];
    crowd::Level level;
    level.id = static_cast<int>(c);
    for (const crowd::WalkableArea& a : levels[0].regions) {
      const glm::dvec2 p = a.outer.front() - o;
      if (p.x > -1 && p.x < 21 && p.y > -1 && p.y < 13) level.walkable.push_back(a);
    }
    for (const building::ExitInfo& e : b.exits) {
      const glm::dvec2 centre = e.position + o - 0.25 * e.outward;  // just inside the door
      const glm::dvec2 along(-e.outward.y, e.outward.x);
      const glm::dvec2 h = 0.5 * (e.width - 0.2) * along, d = 0.2 * e.outward;
      level.exits.push_back({fmt::format("{}-{}", e.name, c), {centre - h - d, centre + h - d, centre + h + d, centre - h + d}});
    }
    plan.levels.push_back(std::move(level));
    Scene::Group g;
    g.level = static_cast<int>(c);
    for (const building::RoomInfo& r : b.rooms) g.boxes.emplace_back(r.min + o + 0.3, r.max + o - 0.3);
    s.groups.push_back(std::move(g));
  }
  if (auto st = crowd::validateFloorPlan(plan); !st.ok()) die("office plan: " + st.message());
  t0 = Clock::now();
  s.field = std::make_shared<crowd::FloorField>(check(crowd::FloorField::build(plan), "office floor field"));
  s.buildFieldSeconds = seconds(t0);
  s.perGroupMax = 300;
  return s;
}

Scene openFloor() {
  Scene s;
  s.name = "open 100x100";
  core::Mesh m;
  m.name = "open-floor";
  addFloor(m, 0, 0, 100, 100);
  for (int j = 1; j < 10; ++j)
    for (int i = 1; i < 10; ++i) addBox(m, {i * 10.0 - 0.3, j * 10.0 - 0.3}, {i * 10.0 + 0.3, j * 10.0 + 0.3}, 2.5);
  auto t0 = Clock::now();
  s.detourMesh = check(crowd::buildNavMesh(m), "navmesh r=0.2");
  auto planMesh = check(crowd::buildNavMesh(m, unerodedOptions(m)), "navmesh r=0");
  s.buildNavSeconds = seconds(t0);
  const std::vector<crowd::Exit> exits = {{"south", crowd::rectangle(48, 0.1, 52, 0.6)},
                                          {"north", crowd::rectangle(48, 99.4, 52, 99.9)},
                                          {"west", crowd::rectangle(0.1, 48, 0.6, 52)},
                                          {"east", crowd::rectangle(99.4, 48, 99.9, 52)}};
  auto plan = check(crowd::floorPlanFromNavMesh(planMesh, exits), "open floor plan");
  t0 = Clock::now();
  s.field = std::make_shared<crowd::FloorField>(check(crowd::FloorField::build(plan), "open floor field"));
  s.buildFieldSeconds = seconds(t0);
  s.groups.push_back({0, {{{1.0, 1.0}, {99.0, 99.0}}}});
  return s;
}

struct Start {
  int level;
  glm::dvec2 p;
  int exit;
};

// N start positions: uniform in the groups' boxes, at least 0.45 m apart, 0.3 m clear of the walls by
// bsvr's field and on DetourCrowd's (eroded) mesh, so both models accept every agent.
std::vector<Start> placeAgents(const Scene& s, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const int groups = std::min<int>(static_cast<int>(s.groups.size()), (n + s.perGroupMax - 1) / s.perGroupMax);
  std::vector<Start> out;
  std::unordered_map<long long, std::vector<glm::dvec2>> hash;  // 0.5 m cells per level
  auto key = [](int level, int cx, int cy) { return (static_cast<long long>(level) << 40) ^ (static_cast<long long>(cx) << 20) ^ cy; };
  for (int g = 0; g < groups; ++g) {
    const Scene::Group& grp = s.groups[static_cast<std::size_t>(g)];
    const int want = n / groups + (g < n % groups ? 1 : 0);
    double totalArea = 0;
    for (const auto& [lo, hi] : grp.boxes) totalArea += (hi.x - lo.x) * (hi.y - lo.y);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int placed = 0, tries = 0;
    while (placed < want) {
      if (++tries > want * 2000) die(fmt::format("{}: could not place {} agents in group {}", s.name, want, g));
      double pick = u(rng) * totalArea;
      std::size_t bi = 0;
      for (; bi + 1 < grp.boxes.size(); ++bi) {
        const auto& [lo, hi] = grp.boxes[bi];
        const double a = (hi.x - lo.x) * (hi.y - lo.y);
        if (pick < a) break;
        pick -= a;
      }
      const auto& [lo, hi] = grp.boxes[bi];
      const glm::dvec2 p(lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y));
      if (!s.field->walkable(grp.level, p) || s.field->wallDistance(grp.level, p) < 0.3) continue;
      const int cx = static_cast<int>(std::floor(p.x / 0.5)), cy = static_cast<int>(std::floor(p.y / 0.5));
      bool clear = true;
      for (int dy = -1; dy <= 1 && clear; ++dy)
        for (int dx = -1; dx <= 1 && clear; ++dx) {
          auto it = hash.find(key(grp.level, cx + dx, cy + dy));
          if (it == hash.end()) continue;
          for (const glm::dvec2& q : it->second)
            if (glm::length(q - p) < 0.45) clear = false;
        }
      if (!clear) continue;
      const auto snapped = s.detourMesh.nearestPoint({p, 0.0}, {0.05, 0.05, 0.5});
      if (!snapped || glm::length(glm::dvec2(*snapped) - p) > 0.01) continue;
      const int exit = s.field->nearestExit(grp.level, p);
      if (exit < 0) continue;
      hash[key(grp.level, cx, cy)].push_back(p);
      out.push_back({grp.level, p, exit});
      ++placed;
    }
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

constexpr int kWarmup = 3, kSteps = 20;
constexpr int kCorridorPolys = 256;  // dtCrowd::init gives every corridor m_maxPathResult = 256 polygons
constexpr double kDt = 0.05, kSpeed = 1.34, kRadius = 0.2;

double runBsvr(const Scene& s, const std::vector<Start>& starts, int threads) {
  crowd::CrowdOptions o;
  o.dt = kDt;
  o.agentRadius = kRadius;
  o.threads = threads;
  auto c = check(crowd::Crowd::create(s.field, o), "bsvr crowd");
  std::vector<crowd::AgentDesc> agents;
  agents.reserve(starts.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    crowd::AgentDesc a;
    a.id = std::to_string(i);
    a.position = starts[i].p;
    a.level = starts[i].level;
    a.speed = crowd::Distribution::fixed(kSpeed);
    a.exitChoice = crowd::ExitChoice::Nearest;
    agents.push_back(std::move(a));
  }
  if (auto st = c.addAgents(agents); !st.ok()) die("bsvr addAgents: " + st.message().substr(0, 2000));
  std::vector<double> ms;
  for (int i = 0; i < kWarmup + kSteps; ++i) {
    const auto t0 = Clock::now();
    c.step();
    if (i >= kWarmup) ms.push_back(1e3 * seconds(t0));
  }
  return median(ms);
}

// Returns ms per update, and counts agents whose corridor was cut at DetourCrowd's 256 polygons.
double runDetour(const Scene& s, const std::vector<Start>& starts, int& truncated, int& noPath) {
  const std::vector<std::uint8_t>& bytes = s.detourMesh.detourData();
  auto* data = static_cast<unsigned char*>(dtAlloc(static_cast<int>(bytes.size()), DT_ALLOC_PERM));
  std::memcpy(data, bytes.data(), bytes.size());
  dtNavMesh* nav = dtAllocNavMesh();
  if (dtStatusFailed(nav->init(data, static_cast<int>(bytes.size()), DT_TILE_FREE_DATA))) die("dtNavMesh init");
  dtNavMeshQuery* query = dtAllocNavMeshQuery();
  if (dtStatusFailed(query->init(nav, 65535))) die("dtNavMeshQuery init");
  dtCrowd* crowd = dtAllocCrowd();
  if (!crowd->init(static_cast<int>(starts.size()), kRadius, nav)) die("dtCrowd init");
  dtObstacleAvoidanceParams oa = *crowd->getObstacleAvoidanceParams(3);  // the demo's "high" quality
  crowd->setObstacleAvoidanceParams(3, &oa);
  dtQueryFilter filter;
  filter.setIncludeFlags(0xffff);
  const float ext[3] = {0.5f, 1.0f, 0.5f};
  truncated = noPath = 0;
  std::vector<dtPolyRef> path(8192);
  for (const Start& st : starts) {
    dtCrowdAgentParams ap;
    std::memset(&ap, 0, sizeof(ap));
    ap.radius = static_cast<float>(kRadius);
    ap.height = 1.5f;
    ap.maxAcceleration = 8.0f;
    ap.maxSpeed = static_cast<float>(kSpeed);
    ap.collisionQueryRange = ap.radius * 12.0f;
    ap.pathOptimizationRange = ap.radius * 30.0f;
    ap.updateFlags = DT_CROWD_ANTICIPATE_TURNS | DT_CROWD_OPTIMIZE_VIS | DT_CROWD_OPTIMIZE_TOPO |
                     DT_CROWD_OBSTACLE_AVOIDANCE | DT_CROWD_SEPARATION;
    ap.obstacleAvoidanceType = 3;
    ap.separationWeight = 2.0f;
    const glm::dvec3 p = crowd::toRecast({st.p, 0.0});
    const float pos[3] = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
    const int idx = crowd->addAgent(pos, &ap);
    if (idx < 0) die("dtCrowd addAgent");
    // The exit's centre, on the eroded mesh.
    glm::dvec2 c(0.0);
    for (const glm::dvec2& q : s.field->exit(st.exit).polygon) c += q;
    c /= static_cast<double>(s.field->exit(st.exit).polygon.size());
    const glm::dvec3 g = crowd::toRecast({c, 0.0});
    const float gc[3] = {static_cast<float>(g.x), static_cast<float>(g.y), static_cast<float>(g.z)};
    const float bigExt[3] = {1.0f, 1.0f, 1.0f};
    dtPolyRef startRef = 0, goalRef = 0;
    float sp[3], gp[3];
    query->findNearestPoly(pos, ext, &filter, &startRef, sp);
    query->findNearestPoly(gc, bigExt, &filter, &goalRef, gp);
    int n = 0;
    if (!startRef || !goalRef ||
        dtStatusFailed(query->findPath(startRef, goalRef, sp, gp, &filter, path.data(), &n, 8192)) || n == 0) {
      ++noPath;
      crowd->requestMoveTarget(idx, goalRef, gp);
      continue;
    }
    dtCrowdAgent* ag = crowd->getEditableAgent(idx);
    const int keep = std::min(n, kCorridorPolys);
    if (keep < n) ++truncated;
    float end[3];
    if (keep < n) query->closestPointOnPolyBoundary(path[static_cast<std::size_t>(keep - 1)], gp, end);
    else dtVcopy(end, gp);
    ag->corridor.reset(startRef, sp);
    ag->corridor.setCorridor(end, path.data(), keep);
    ag->boundary.reset();
    ag->partial = keep < n;
    ag->targetRef = goalRef;
    dtVcopy(ag->targetPos, gp);
    ag->targetState = DT_CROWDAGENT_TARGET_VALID;
    ag->targetReplan = false;
    ag->targetReplanTime = 0.0f;
  }
  std::vector<double> ms;
  for (int i = 0; i < kWarmup + kSteps; ++i) {
    const auto t0 = Clock::now();
    crowd->update(static_cast<float>(kDt), nullptr);
    if (i >= kWarmup) ms.push_back(1e3 * seconds(t0));
  }
  dtFreeCrowd(crowd);
  dtFreeNavMeshQuery(query);
  dtFreeNavMesh(nav);
  return median(ms);
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::string(argv[1]) == "--quick";
  std::vector<int> counts = {1000, 2000, 5000, 10000};
  if (quick) counts = {1000, 2000};
  std::printf("bench_crowd: ms per step (dt %.2f s, median of %d steps), bsvr CFSM 2 threads / 1 thread vs "
              "DetourCrowd (1 thread)\n",
              kDt, kSteps);
  std::vector<Scene> scenes;
  scenes.push_back(officeCampus());
  scenes.push_back(openFloor());
  for (const Scene& s : scenes)
    std::printf("scene %-13s navmesh %d polys (2 builds %.2f s), floor field %d levels %d exits %.2f s\n",
                s.name.c_str(), s.detourMesh.stats().polygons, s.buildNavSeconds, s.field->levelCount(),
                s.field->exitCount(), s.buildFieldSeconds);
  std::printf("\n| scene         | agents | bsvr 2 thr ms | bsvr 1 thr ms | DetourCrowd ms | Detour / bsvr(2) |\n");
  std::printf("|---------------|-------:|--------------:|--------------:|---------------:|-----------------:|\n");
  for (const Scene& s : scenes)
    for (int n : counts) {
      const auto starts = placeAgents(s, n, 42 + static_cast<std::uint64_t>(n));
      const double b2 = runBsvr(s, starts, 2);
      const double b1 = runBsvr(s, starts, 1);
      int truncated = 0, noPath = 0;
      const double d = runDetour(s, starts, truncated, noPath);
      std::printf("| %-13s | %6d | %13.2f | %13.2f | %14.2f | %16.2f |%s\n", s.name.c_str(), n, b2, b1, d, d / b2,
                  truncated || noPath ? fmt::format(" (Detour: {} corridors cut at 256 polys, {} without path)",
                                                    truncated, noPath)
                                            .c_str()
                                      : "");
      std::fflush(stdout);
    }
  return 0;
}
