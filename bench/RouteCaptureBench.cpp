// Issue 3's numbers: route generation on a real map (the Willow Garage office, 1165 x 945 cells at
// 5 cm, from the external data folder) and on the sample office, and the simulated ARC's sensor
// rates (laser scan pairs, RGB-D frames with the Kinect noise model, 4096 x 2048 panoramas).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/mapping/capture/CaptureSession.h"
#include "bsvr/mapping/route/Coverage.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/sim/SimulatedRobot.h"

namespace fs = std::filesystem;
using namespace bsvr;

namespace {

fs::path externalData() {
  if (const char* e = std::getenv("BSVR_EXTERNAL_DATA")) return e;
  return BSVR_EXTERNAL_DATA_DIR;
}

// The sample office, generated once into the build tree.
const fs::path& officeDir() {
  static const fs::path dir = [] {
    const fs::path out = fs::path(BSVR_BINARY_DIR) / "bench-office";
    auto desc = building::readDescription(fs::path(BSVR_SOURCE_DIR) / "assets/buildings/office");
    core::SilentProgress progress;
    auto gen = building::generate(*desc, {}, progress);
    if (!gen || !building::writeGenerated(*gen, out)) std::abort();
    return out;
  }();
  return dir;
}

void routeOn(benchmark::State& state, const core::OccupancyGrid& grid) {
  mapping::RouteOptions options;
  std::size_t nodes = 0, stops = 0;
  double length = 0, coverage = 0;
  for (auto _ : state) {
    core::SilentProgress progress;
    auto graph = mapping::buildRouteGraph(grid, options, progress);
    if (!graph) return state.SkipWithError(graph.message().c_str());
    auto route = mapping::planRoute(*graph, grid, std::nullopt, options);
    if (!route) return state.SkipWithError(route.message().c_str());
    nodes = graph->nodes.size();
    stops = route->nodes.size();
    length = route->length;
    state.PauseTiming();
    coverage = mapping::computeCoverage(grid, *route, options).ratio;
    state.ResumeTiming();
  }
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["stops"] = static_cast<double>(stops);
  state.counters["length_m"] = length;
  state.counters["coverage"] = coverage;
}

void BM_RouteWillow(benchmark::State& state) {
  const fs::path pgm = externalData() / "maps/willow-full-0.05.pgm";
  if (!fs::exists(pgm)) return state.SkipWithError(("external data not found: " + pgm.string()).c_str());
  io::MapMetadata meta;
  meta.resolution = 0.05;
  auto grid = io::readPgmGrid(pgm, meta);
  if (!grid) return state.SkipWithError(grid.message().c_str());
  routeOn(state, *grid);
}

void BM_RouteSampleOffice(benchmark::State& state) {
  auto grid = io::readMapYaml(officeDir() / "grid.yaml");
  if (!grid) return state.SkipWithError(grid.message().c_str());
  routeOn(state, *grid);
}

std::unique_ptr<sim::SimulatedRobot> robot(int panoramaWidth) {
  sim::SimOptions o;
  o.panoramaWidth = panoramaWidth;
  auto r = sim::SimulatedRobot::create(o, officeDir());
  return r ? std::move(*r) : nullptr;
}

void BM_SimLaserScanPair(benchmark::State& state) {
  auto r = robot(256);
  if (!r) return state.SkipWithError("cannot create the simulated robot");
  for (auto _ : state) benchmark::DoNotOptimize(r->scan());
  state.counters["scans_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SimRgbdFrame(benchmark::State& state) {
  auto r = robot(256);
  if (!r) return state.SkipWithError("cannot create the simulated robot");
  (void)r->captureRgbd();  // GL set-up outside the timing
  for (auto _ : state) {
    r->drive(0.0, 0.5, 1.0 / 30.0);  // a new view every frame
    auto f = r->captureRgbd();
    if (!f) return state.SkipWithError(f.message().c_str());
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SimPanorama4096(benchmark::State& state) {
  auto r = robot(4096);
  if (!r) return state.SkipWithError("cannot create the simulated robot");
  (void)r->capturePanorama();
  for (auto _ : state) {
    auto p = r->capturePanorama();
    if (!p) return state.SkipWithError(p.message().c_str());
  }
}

// Capture frames/s: the robot follows the route on the sample office's grid (prior map, so the
// exploration's minutes are left out), localising at 10 Hz and recording RGB-D at 30 Hz plus
// panoramas (width = the argument) every 2 m and at route nodes, PNGs written to disk, for 20 s of
// robot time. Wall frames/s is what matters: at 30 Hz the recording is real-time when >= 30.
void BM_CaptureOnPriorMap(benchmark::State& state) {
  auto grid = io::readMapYaml(officeDir() / "grid.yaml");
  if (!grid) return state.SkipWithError(grid.message().c_str());
  mapping::CaptureSummary last;
  for (auto _ : state) {
    auto r = robot(static_cast<int>(state.range(0)));
    if (!r) return state.SkipWithError("cannot create the simulated robot");
    mapping::CaptureOptions o;
    o.priorMap = *grid;
    o.initialPose = *r->truePose();
    o.captureTimeLimit = 20.0;
    const fs::path out = fs::path(BSVR_BINARY_DIR) / "bench-capture";
    fs::remove_all(out);
    core::SilentProgress progress;
    auto summary = mapping::runCapture(*r, o, out, progress);
    if (!summary) return state.SkipWithError(summary.message().c_str());
    last = *summary;
  }
  state.counters["rgbd_frames"] = static_cast<double>(last.rgbdFrames);
  state.counters["panoramas"] = static_cast<double>(last.panoramas);
  state.counters["frames_per_s_wall"] = last.rgbdFrames / std::max(1e-9, last.captureWallSeconds);
  state.counters["loc_rms_cm"] = 100.0 * last.localization.rmsPosition;
}

}  // namespace

BENCHMARK(BM_CaptureOnPriorMap)->Arg(1024)->Arg(4096)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_RouteWillow)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_RouteSampleOffice)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_SimLaserScanPair)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SimRgbdFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);
BENCHMARK(BM_SimPanorama4096)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

BENCHMARK_MAIN();
