// app: `bsvr capture` (the simulated ARC explores a generated building, maps it, plans the paper's
// route and records RGB-D + panoramas along it) and `bsvr route` (the route on any occupancy grid).
#include <glm/geometric.hpp>

#include <chrono>
#include <cstdio>

#include "Commands.h"
#include "bsvr/core/Log.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/mapping/capture/CaptureSession.h"
#include "bsvr/mapping/route/Coverage.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteImage.h"
#include "bsvr/mapping/route/RouteJson.h"
#include "bsvr/sim/SimulatedRobot.h"

namespace bsvr::app {
namespace fs = std::filesystem;


int runCapture(const CaptureArgs& args) {
  sim::SimOptions simOptions;
  simOptions.seed = args.seed;
  simOptions.panoramaWidth = args.panoramaWidth;
  if (args.start) simOptions.start = sim::StartPose{args.start->x, args.start->y, args.start->z};
  auto robot = sim::SimulatedRobot::create(simOptions, args.building);
  if (!robot) return error(robot.message());

  mapping::CaptureOptions options;
  options.seed = args.seed;
  // The operator puts the robot down at a known spot, so the map is in the building's frame and the
  // recording can be scored against the building's truth directly.
  options.initialPose = *(*robot)->truePose();
  options.rgbdHz = args.rgbdHz;
  options.panoramaEveryMetres = args.panoramaEvery;
  options.captureTimeLimit = args.captureSeconds;
  if (args.nodOff) options.nod.enabled = false;
  if (args.nod) {
    options.nod.low = args.nod->x;
    options.nod.high = args.nod->y;
    options.nod.period = args.nod->z;
  }
  options.software = std::string("bsvr ") + BSVR_VERSION;
  if (args.grid) {
    auto grid = io::readMapYaml(*args.grid);
    if (!grid) return error(grid.message());
    options.priorMap = std::move(*grid);
  }

  core::ConsoleProgress progress;
  core::CancelOnSignal cancelOnCtrlC(progress);
  auto summary = mapping::runCapture(**robot, options, args.out, progress);
  if (!summary) return error(summary.message());
  const auto& s = *summary;
  std::printf("bsvr capture: %s\n", args.out.string().c_str());
  if (s.explored)
    std::printf("  exploration: %.0f s, %.1f m, %zu frontier goals; pose error RMS %.3f m / %.2f deg (max %.3f m)\n",
                s.explorationSeconds, s.explorationDistance, s.frontierGoals, s.slam.rmsPosition, s.slam.rmsYawDeg,
                s.slam.maxPosition);
  else
    std::printf("  exploration: skipped, prior grid %s\n", args.grid->string().c_str());
  std::printf("  route: %zu stops (graph: %zu A, %zu B, %zu C), %.1f m with the reverse pass, coverage %.1f %%\n",
              s.routeNodes, s.routeA, s.routeB, s.routeC, s.routeLength, 100.0 * s.coverage);
  std::printf("  capture: %.0f s, %.1f m, %zu RGB-D frames, %zu panoramas, %zu scans%s\n", s.captureSeconds,
              s.capturedDistance, s.rgbdFrames, s.panoramas, s.scans, s.completed ? "" : " (stopped early)");
  std::printf("  localisation on the grid: RMS %.3f m / %.2f deg, max %.3f m / %.2f deg (%zu updates)\n",
              s.localization.rmsPosition, s.localization.rmsYawDeg, s.localization.maxPosition,
              s.localization.maxYawDeg, s.localization.updates);
  std::printf("  wall time %.1f s (route following and recording %.1f s: %.1f RGB-D frames/s)\n", s.wallSeconds,
              s.captureWallSeconds, s.captureWallSeconds > 0 ? s.rgbdFrames / s.captureWallSeconds : 0.0);
  return s.completed || args.captureSeconds > 0 ? 0 : 3;
}

int runRoute(const RouteArgs& args) {
  auto grid = io::readMapYaml(args.grid);
  if (!grid) return error(grid.message());
  mapping::RouteOptions options;
  options.wallDistance = args.wallDistance;
  options.nodeSpacing = args.nodeSpacing;
  options.robotRadius = args.robotRadius;
  core::ConsoleProgress progress;
  core::CancelOnSignal cancelOnCtrlC(progress);
  const auto start = std::chrono::steady_clock::now();
  auto graph = mapping::buildRouteGraph(*grid, options, progress);
  if (!graph) return error(graph.message());
  std::optional<glm::dvec2> from;
  if (args.start) from = glm::dvec2(args.start->x, args.start->y);
  auto route = mapping::planRoute(*graph, *grid, from, options);
  if (!route) return error(route.message());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (core::Status s = mapping::writeRouteJson(*graph, *route, args.out); !s) return error(s.message());
  const mapping::CoverageResult coverage = mapping::computeCoverage(*grid, *route, options);
  if (args.png)
    if (core::Status s = io::writePng(mapping::drawRoute(*grid, *graph, *route), *args.png); !s) return error(s.message());
  std::printf("bsvr route: %s: %zu nodes (%zu A, %zu B, %zu C), %zu adjacent + %zu reachable edges, %zu islands\n",
              args.grid.string().c_str(), graph->nodes.size(), graph->count(mapping::RouteNodeType::A),
              graph->count(mapping::RouteNodeType::B), graph->count(mapping::RouteNodeType::C),
              graph->count(mapping::RouteEdgeType::Adjacent), graph->count(mapping::RouteEdgeType::Reachable),
              graph->islands.size());
  std::printf("  route: %zu stops, %.1f m (reverse pass included), coverage %.1f %% of %zu wall cells, %.2f s\n",
              route->nodes.size(), route->length, 100.0 * coverage.ratio, coverage.total, seconds);
  return 0;
}

}  // namespace bsvr::app
