// app: `bsvr polygonize` — see PolygonizeCommands.h.
#include "PolygonizeCommands.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <system_error>

#include "Commands.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/polygon/Polygonizer.h"

namespace bsvr::app {

int runPolygonize(const PolygonizeArgs& args) {
  namespace fs = std::filesystem;
  using Clock = std::chrono::steady_clock;
  const fs::path cloudPath = args.mapDir / "cloud.ply";
  const fs::path outDir = args.out.value_or(args.mapDir);
  std::error_code ec;
  if (!fs::is_directory(outDir, ec) && !fs::create_directories(outDir, ec))
    return error("bsvr polygonize: " + outDir.string() + ": cannot create the folder: " + ec.message());

  const auto t0 = Clock::now();
  auto cloud = io::readPly(cloudPath);
  if (!cloud) return error(cloud.message());
  const double readSeconds = std::chrono::duration<double>(Clock::now() - t0).count();

  mapping::PolygonOptions options;
  options.voxelSize = args.voxel;
  options.cellSize = args.cell;
  options.inlierDistance = args.inlierDistance;
  options.minPlanePoints = args.minPlanePoints;
  options.residualVoxelSize = args.residualVoxel;
  options.texelSize = args.texel;
  options.maxTextureSize = args.maxTexture;
  options.texture = !args.noTexture;
  options.threads = args.threads;
  core::ConsoleProgress progress;
  core::CancelOnSignal onSignal(progress);
  auto map = mapping::polygonize(*cloud, options, progress);
  if (!map) return error(map.message());
  cloud = core::PointCloud{};  // free the input before writing and evaluating

  const auto tw = Clock::now();
  if (auto st = mapping::writePolygonMap(*map, outDir); !st) return error(st.message());
  const double writeSeconds = std::chrono::duration<double>(Clock::now() - tw).count();

  nlohmann::json summary = nlohmann::json::parse(mapping::toJson(*map));
  summary.erase("plane_list");
  summary.erase("parameters");
  summary["read_s"] = readSeconds;
  summary["write_s"] = writeSeconds;
  summary["out"] = outDir.string();
  if (args.truth) {
    auto truthModel = io::readGltf(*args.truth / "truth.glb");
    if (!truthModel) return error(truthModel.message());
    std::optional<core::OccupancyGrid> grid;
    if (fs::exists(*args.truth / "grid.yaml")) {
      auto g = io::readMapYaml(*args.truth / "grid.yaml");
      if (!g) return error(g.message());
      grid = std::move(*g);
    }
    const auto te = Clock::now();
    auto ev = mapping::evaluatePolygonMap(*map, truthModel->flatten(), grid ? &*grid : nullptr, args.sampleSpacing);
    if (!ev) return error(ev.message());
    summary["evaluation"] = nlohmann::json::parse(mapping::toJson(*ev));
    summary["evaluation"]["truth"] = args.truth->string();
    summary["evaluation"]["seconds"] = std::chrono::duration<double>(Clock::now() - te).count();
  }
  std::printf("%s\n", summary.dump(2).c_str());
  return 0;
}

}  // namespace bsvr::app
