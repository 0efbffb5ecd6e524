// bench_physics (issue 6): 1,000 operation targets (boxes, cylinders, convex hulls and HACD
// decompositions of the sample office's chair and table) on a ground plane under El Centro 1940 NS
// scaled to 0.5 g, stepped at 240 Hz. Reports the real-time factor (simulated s per wall s) over the
// strong-motion part of the record. No peer: the issue asks for the absolute number.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "bsvr/building/Description.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Progress.h"
#include "bsvr/hazards/GroundMotion.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/physics/World.h"

namespace {
using namespace bsvr;
const glm::dquat kIdentity(1, 0, 0, 0);

struct Setup {
  std::unique_ptr<physics::World> world;
  std::vector<physics::BodyId> bodies;
  double pga = 0.0;
};

// Where targets go: count base positions. On a plane, a 1.6 m grid; in the sample office, the free
// cells of its ideal grid on a 0.5 m lattice, at least 0.3 m from any wall, in lattice order.
std::vector<glm::dvec2> spots(int count, const building::GeneratedBuilding* office) {
  std::vector<glm::dvec2> out;
  if (!office) {
    const int side = int(std::ceil(std::sqrt(double(count))));
    for (int i = 0; i < count; ++i) out.push_back({1.6 * (i % side), 1.6 * (i / side)});
    return out;
  }
  const core::OccupancyGrid& g = office->grid;
  const int reach = int(std::ceil(0.3 / g.resolution()));
  for (double y = office->boundsMin.y + 0.4; y < office->boundsMax.y - 0.3; y += 0.5)
    for (double x = office->boundsMin.x + 0.4; x < office->boundsMax.x - 0.3; x += 0.5) {
      int cx = 0, cy = 0;
      if (!g.worldToCell({x, y}, cx, cy) || g.state(cx, cy) != core::CellState::Free) continue;
      bool clear = true;
      for (int dy = -reach; dy <= reach && clear; ++dy)
        for (int dx = -reach; dx <= reach && clear; ++dx)
          clear = !g.contains(cx + dx, cy + dy) || g.state(cx + dx, cy + dy) != core::CellState::Occupied;
      if (clear) out.push_back({x, y});
    }
  return out;
}

std::unique_ptr<Setup> build(int count, int solverIterations, bool inOffice = false) {
  const std::filesystem::path data = BSVR_EXTERNAL_DATA_DIR, source = BSVR_SOURCE_DIR;
  auto record = hazards::readSeries(data / "ground-motion/elcentro-1940-ns.txt", 0.02, "mps2");
  if (!record) {
    std::fprintf(stderr, "bench_physics: %s\n", record.message().c_str());
    return nullptr;
  }
  hazards::GroundComponents components;
  components.horizontal1 = *record;
  hazards::GroundMotionOptions mo;
  mo.scale_to_pga_g = 0.5;
  mo.start_s = 0.5;  // targets settle first
  auto motion = hazards::GroundMotion::create(components, mo);
  if (!motion) {
    std::fprintf(stderr, "bench_physics: %s\n", motion.message().c_str());
    return nullptr;
  }
  std::vector<physics::Shape> shapes;
  std::vector<double> masses;
  shapes.push_back(physics::Shape::box({0.3, 0.2, 0.4}, core::Pose(kIdentity, {0, 0, 0.4})));  // cabinet
  masses.push_back(40.0);
  shapes.push_back(physics::Shape::cylinder(0.15, 0.3, core::Pose(kIdentity, {0, 0, 0.3})));  // bin
  masses.push_back(5.0);
  for (const char* name : {"chair.glb", "table.glb"}) {
    auto model = io::readGltf(source / "assets/models" / name);
    if (!model) {
      std::fprintf(stderr, "bench_physics: %s\n", model.message().c_str());
      return nullptr;
    }
    const core::Mesh mesh = model->flatten();
    physics::ShapeFromMeshOptions hull, parts;
    parts.method = physics::ShapeFromMeshOptions::Method::Decomposition;
    shapes.push_back(*physics::shapeFromMesh(mesh, hull));
    masses.push_back(name[0] == 'c' ? 7.0 : 25.0);
    shapes.push_back(*physics::shapeFromMesh(mesh, parts));
    masses.push_back(name[0] == 'c' ? 7.0 : 25.0);
  }
  auto s = std::make_unique<Setup>();
  physics::WorldOptions wo;  // 1/240 s steps
  wo.solverIterations = solverIterations;
  s->world = std::move(physics::createWorld(wo)).value();
  // In the office, as bsvr simulate does on a map: the floor at z = 0 is the infinite plane, the
  // walls (with their door openings and lintels) a triangle mesh.
  s->world->addGroundPlane(0.0, 1.0, 0.0);
  std::optional<building::GeneratedBuilding> office;
  if (inOffice) {
    // The sample office's exact geometry (walls, floor, lintels) stands in for its polygon map.
    auto desc = building::readDescription(source / "assets/buildings/office");
    core::Progress quiet;
    auto generated = desc ? building::generate(*desc, {}, quiet) : core::Result<building::GeneratedBuilding>(desc.error());
    if (!generated) {
      std::fprintf(stderr, "bench_physics: %s\n", generated.message().c_str());
      return nullptr;
    }
    office = std::move(*generated);
    core::Mesh walls;
    const auto transforms = office->truth.worldTransforms();
    for (std::size_t n = 0; n < office->truth.nodes.size(); ++n)
      if (office->truth.nodes[n].name == "walls")
        walls.append(office->truth.meshes[std::size_t(office->truth.nodes[n].mesh)], transforms[n]);
    if (auto id = s->world->addStaticMesh(walls, 1.0, 0.0); !id) {
      std::fprintf(stderr, "bench_physics: %s\n", id.message().c_str());
      return nullptr;
    }
  }
  const std::vector<glm::dvec2> where = spots(count, office ? &*office : nullptr);
  // In the office the lattice is 0.5 m: tables (1.2 m) do not fit, so chairs, cabinets and bins.
  const std::vector<std::size_t> kinds = office ? std::vector<std::size_t>{0, 1, 2, 3}
                                                : std::vector<std::size_t>{0, 1, 2, 3, 4, 5};
  for (int i = 0; i < count && i < int(where.size()); ++i) {
    const std::size_t k = kinds[std::size_t(i) % kinds.size()];
    physics::BodyDesc d;
    d.name = "t" + std::to_string(i);
    d.shape = shapes[k];
    d.mass = masses[k];
    d.friction = 0.4;
    d.pose = core::Pose::fromXYYaw(where[std::size_t(i)].x, where[std::size_t(i)].y, office ? 0.0 : 0.1 * i);
    s->bodies.push_back(*s->world->addBody(d));
  }
  if (int(s->bodies.size()) < count)
    std::fprintf(stderr, "bench_physics: only %zu of %d targets fit in the office\n", s->bodies.size(), count);
  s->pga = motion->pga();
  s->world->setGroundMotion([m = std::move(*motion)](double t) {
    const hazards::GroundState g = m.at(t);
    return physics::GroundState{g.displacement, g.velocity};
  });
  s->world->step(0.5);
  return s;
}

// One iteration = one fixed step; 2,400 steps = 10 s of the record from its start (the strong
// motion of El Centro is within 1.5-6 s).
void BM_ElCentro1000Targets(benchmark::State& state) {
  auto s = build(int(state.range(0)), int(state.range(1)), state.range(2) != 0);
  if (!s) {
    state.SkipWithError("setup failed (see stderr)");
    return;
  }
  const double h = s->world->options().fixedStep;
  for (auto _ : state) s->world->step(h);
  int asleep = 0, toppled = 0;
  for (auto id : s->bodies) {
    asleep += s->world->sleeping(id) ? 1 : 0;
    toppled += s->world->pose(id).rotate({0, 0, 1}).z < std::cos(0.5) ? 1 : 0;  // tilted > ~29 deg
  }
  state.counters["rtf"] = benchmark::Counter(double(state.iterations()) * h, benchmark::Counter::kIsRate);
  state.counters["sim_s"] = double(state.iterations()) * h;
  state.counters["pga_g"] = s->pga / 9.80665;
  state.counters["bodies"] = double(s->world->bodyCount());
  state.counters["asleep"] = asleep;
  state.counters["toppled"] = toppled;
}
// Args: targets, solver iterations (10 = WorldOptions' default, as Bullet's; 20 for comparison),
// 0 = ground plane, 1 = in the sample office (its walls and floor as a triangle mesh).
BENCHMARK(BM_ElCentro1000Targets)
    ->Args({1000, 10, 0})
    ->Args({1000, 20, 0})
    ->Args({1000, 10, 1})
    ->Iterations(2400)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
