// app: `bsvr map REC --out MAPDIR` — the mapper (mapping/mapper) on a recording, run as a background
// MapJob that this thread polls for the progress bar; Ctrl-C cancels it, leaving a checkpoint that
// `--resume` continues from.
#include <chrono>
#include <cstdio>
#include <thread>

#include "Commands.h"
#include "bsvr/core/Log.h"
#include "bsvr/core/Progress.h"
#include "bsvr/mapping/mapper/MapJob.h"
#include "bsvr/mapping/rgbd/Recording.h"

namespace bsvr::app {
namespace fs = std::filesystem;

int runMap(const MapArgs& args) {
  mapping::MapOptions options;
  if (args.mode == "robot")
    options.mode = mapping::SuperimposeMode::Robot;
  else if (args.mode == "handheld")
    options.mode = mapping::SuperimposeMode::Handheld;
  else if (args.mode != "auto")
    return error("bsvr map: --mode: expected robot, handheld or auto, got '" + args.mode + "'");
  if (args.intrinsics) {
    // The image size is taken from the recording's first colour image (openRecording).
    auto k = mapping::parseIntrinsics(*args.intrinsics, 0, 0);
    if (!k) return error("bsvr map: --intrinsics: " + k.message());
    options.recording.intrinsics = *k;
  }
  options.resume = args.resume;
  options.firstFrame = args.firstFrame;
  options.maxFrames = args.maxFrames;
  options.frameStride = args.frameStride;
  options.checkpointEvery = args.checkpointEvery;
  std::error_code ec;
  if (!args.resume && fs::exists(args.out) && !fs::is_empty(args.out, ec))
    return error("bsvr map: " + args.out.string() + " exists and is not empty (use --resume to continue a run)");
  fs::create_directories(args.out, ec);
  if (ec) return error("bsvr map: " + args.out.string() + ": " + ec.message());

  core::ConsoleProgress bar;
  core::CancelOnSignal cancelOnCtrlC(bar);
  auto job = mapping::MapJob::start(args.recording, args.out, options);
  std::string stage;
  while (true) {
    const mapping::MapJobStatus s = job->status();
    if (bar.cancelled()) job->cancel();
    if (!s.stage.empty() && s.stage != stage) {
      if (!stage.empty()) bar.end();
      stage = s.stage;
      bar.begin(stage, s.total);
    }
    if (!stage.empty()) bar.set(s.done);
    if (s.finished) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  if (!stage.empty()) bar.end();
  auto report = job->wait();
  if (!report) return error(report.message());
  const auto& r = *report;
  std::printf("bsvr map: %s -> %s (%s mode, intrinsics from %s)\n", args.recording.string().c_str(),
              args.out.string().c_str(), r.mode.c_str(), r.intrinsicsSource.c_str());
  std::size_t skipped = 0;
  for (const auto& [why, n] : r.skipped) skipped += n;
  std::printf("  frames: %zu used of %zu, %zu skipped", r.used, r.frames, skipped);
  for (const auto& [why, n] : r.skipped) std::printf(" (%s: %zu)", why.c_str(), n);
  std::printf("; %zu keyframes%s\n", r.keyframes,
              r.mode == "robot" ? (", " + std::to_string(r.noFloor) + " without a floor in view").c_str() : "");
  const double n = static_cast<double>(std::max<std::size_t>(1, r.frames));
  std::printf("  ms per frame (summed per stage; decoding runs beside superimposing): load %.1f, prepare %.1f, floor "
              "%.1f, features %.1f, superimpose %.1f, fuse %.1f\n",
              1e3 * r.times.load / n, 1e3 * r.times.prepare / n, 1e3 * r.times.floor / n, 1e3 * r.times.features / n,
              1e3 * r.times.superimpose / n, 1e3 * r.times.fuse / n);
  if (r.frameLoopSeconds > 0 && !r.resumed)
    std::printf("  %.1f frames/s (%.1f ms per frame, wall)\n", n / r.frameLoopSeconds, 1e3 * r.frameLoopSeconds / n);
  std::printf("  cloud: %zu points", r.points);
  if (r.laserHeightOnOccupied) std::printf(", %.1f %% of laser-height points on occupied cells", 100 * *r.laserHeightOnOccupied);
  std::printf("\n");
  if (r.ateRmse)
    std::printf("  ATE RMSE %.4f m aligned%s over %zu poses\n", *r.ateRmse,
                r.ateRmseUnaligned ? (", " + std::to_string(*r.ateRmseUnaligned) + " m unaligned").c_str() : "",
                r.atePairs);
  std::printf("  wall time %.1f s\n", r.wallSeconds);
  return 0;
}

}  // namespace bsvr::app
