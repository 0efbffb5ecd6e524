// app: `bsvr eval traj` — the TUM benchmark's ATE/RPE of an estimated trajectory, as JSON on stdout;
// `bsvr eval map` — a map bundle against the building's truth mesh and grid, as JSON on stdout.
#include <cstdio>

#include "Commands.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/io/Ply.h"
#include "bsvr/mapping/eval/MapEval.h"
#include "bsvr/mapping/eval/TrajectoryEval.h"

namespace bsvr::app {

int runEvalTraj(const EvalTrajArgs& args) {
  mapping::TrajectoryEvalOptions options;
  options.maxDifference = args.maxDifference;
  options.offset = args.offset;
  options.withScale = args.scale;
  options.align = !args.noAlign;
  options.rpeDelta = args.delta;
  if (args.deltaUnit == "s") options.rpeDeltaUnit = mapping::RpeDeltaUnit::Seconds;
  else if (args.deltaUnit == "f") options.rpeDeltaUnit = mapping::RpeDeltaUnit::Frames;
  else return error("bsvr eval traj: --delta-unit '" + args.deltaUnit + "': expected s or f");
  if (args.interpolate) options.association = mapping::GroundTruthAssociation::Interpolate;
  if (args.scale && args.noAlign) return error("bsvr eval traj: --scale and --no-align exclude each other");

  auto result = mapping::evaluateTrajectoryFiles(args.estimated, args.groundTruth, options);
  if (!result) return error(result.message());
  std::printf("%s\n", mapping::toJson(*result).c_str());
  return 0;
}

int runEvalMap(const EvalMapArgs& args) {
  mapping::MapEvalOptions options;
  options.maxDistance = args.maxDistance;
  options.coverageRadius = args.coverageRadius;
  options.keepUncovered = args.uncovered.has_value();
  auto result = mapping::evaluateMapFiles(args.mapDir, args.truth, options);
  if (!result) return error(result.message());
  if (args.uncovered) {
    core::PointCloud missing;
    for (const glm::vec3& p : result->walls.uncovered) {
      missing.positions.push_back(p);
      missing.colors.push_back({220, 40, 40});
    }
    for (const glm::vec3& p : result->floor.uncovered) {
      missing.positions.push_back(p);
      missing.colors.push_back({40, 80, 220});
    }
    if (missing.empty()) {
      std::fprintf(stderr, "eval map: every counted wall and floor sample is covered; %s not written\n",
                   args.uncovered->string().c_str());
    } else if (core::Status s = io::writePly(missing, *args.uncovered); !s) {
      return error(s.message());
    } else {
      std::fprintf(stderr, "eval map: %zu uncovered wall and %zu floor samples written to %s\n",
                   result->walls.uncovered.size(), result->floor.uncovered.size(), args.uncovered->string().c_str());
    }
  }
  std::printf("%s\n", mapping::toJson(*result).c_str());
  return 0;
}

}  // namespace bsvr::app
