#include "bsvr/mapping/mapper/MapBuilder.h"

#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>

#include "bsvr/core/Log.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Ply.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/eval/TrajectoryEval.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/rgbd/Features.h"

namespace bsvr::mapping {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
constexpr std::string_view kFn = "mapping::buildMap()";
constexpr int kCheckpointVersion = 1;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

nlohmann::json poseJson(const core::Pose& p) {
  const glm::dquat& q = p.rotation();
  return {p.translation().x, p.translation().y, p.translation().z, q.x, q.y, q.z, q.w};
}
core::Pose poseFromJson(const nlohmann::json& j) {
  return core::Pose(glm::dquat(j.at(6).get<double>(), j.at(3).get<double>(), j.at(4).get<double>(), j.at(5).get<double>()),
                    glm::dvec3(j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()));
}

core::Status writeText(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) return core::fail("{}: {}: write failed", kFn, tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) return core::fail("{}: {}: {}", kFn, path.string(), ec.message());
  return {};
}

// One processed frame: its pose when superimposed (empty when skipped).
struct FrameState {
  std::optional<core::Pose> pose;
  std::string skipped;
};

struct Prepared {
  LoadedFrame loaded;
  DepthFrame depth;
  std::vector<Feature> features;
};

// Depth frames handed back after fusion, for the next frames to fill: a fresh VGA DepthFrame is
// ~8 MB of new pages (page faults and zeroing) on every frame.
class DepthFramePool {
 public:
  DepthFrame take() {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_free.empty()) return {};
    DepthFrame f = std::move(m_free.back());
    m_free.pop_back();
    return f;
  }
  void give(DepthFrame&& f) {
    std::lock_guard<std::mutex> lock(m_mutex);
    if (m_free.size() < 4) m_free.push_back(std::move(f));
  }

 private:
  std::mutex m_mutex;
  std::vector<DepthFrame> m_free;
};

nlohmann::json timesJson(const StageTimes& t, std::size_t frames) {
  const double n = static_cast<double>(std::max<std::size_t>(1, frames));
  return {{"total_s", {{"load", t.load}, {"prepare", t.prepare}, {"floor", t.floor}, {"features", t.features},
                       {"superimpose", t.superimpose}, {"fuse", t.fuse}}},
          {"ms_per_frame", {{"load", 1e3 * t.load / n}, {"prepare", 1e3 * t.prepare / n}, {"floor", 1e3 * t.floor / n},
                            {"features", 1e3 * t.features / n}, {"superimpose", 1e3 * t.superimpose / n},
                            {"fuse", 1e3 * t.fuse / n}, {"total", 1e3 * t.total() / n}}}};
}

}  // namespace

core::Result<MapReport> buildMap(const fs::path& recordingDir, const fs::path& outDir, const MapOptions& options,
                                 core::Progress& progress) {
  const auto wallStart = Clock::now();
  auto rec = openRecording(recordingDir, options.recording);
  if (!rec) return rec.error();
  MapReport report;
  report.intrinsicsSource = rec->intrinsicsSource;
  for (const std::string& w : rec->warnings) report.warnings.push_back(w);
  spdlog::info("map: {} frames, intrinsics from {} (fx {:.1f} fy {:.1f} cx {:.1f} cy {:.1f})", rec->frames.size(),
               rec->intrinsicsSource, rec->intrinsics.fx, rec->intrinsics.fy, rec->intrinsics.cx, rec->intrinsics.cy);
  const SuperimposeMode mode =
      options.mode ? *options.mode : (rec->hasOdometry ? SuperimposeMode::Robot : SuperimposeMode::Handheld);
  report.mode = mode == SuperimposeMode::Robot ? "robot" : "handheld";
  if (mode == SuperimposeMode::Robot && !rec->hasOdometry)
    return core::fail("{}: {}: robot mode needs odometry.txt (use --mode handheld for a hand-held sequence)", kFn,
                      recordingDir.string());
  if (mode == SuperimposeMode::Robot && !rec->hasCalibration)
    spdlog::warn("map: {} has no calibration.json: the camera mount is taken as the identity", recordingDir.string());

  // The frames to process.
  const std::size_t first = std::min(options.firstFrame, rec->frames.size());
  const std::size_t stride = std::max<std::size_t>(1, options.frameStride);
  const std::size_t available = (rec->frames.size() - first + stride - 1) / stride;
  report.frames = options.maxFrames ? std::min(available, options.maxFrames) : available;
  // Recording index of the rel-th processed frame.
  auto at = [&](std::size_t rel) { return first + rel * stride; };
  if (report.frames == 0) return core::fail("{}: {}: the recording has no frames", kFn, recordingDir.string());

  // The grid (robot mode, M_s and the laser-height check).
  std::optional<core::OccupancyGrid> grid;
  std::shared_ptr<const LikelihoodField> field;
  if (rec->gridYaml) {
    auto g = io::readMapYaml(*rec->gridYaml);
    if (!g) return g.error();
    grid = std::move(*g);
    if (mode == SuperimposeMode::Robot) {
      LikelihoodFieldOptions fo;
      fo.maxDistance = 0.5;
      auto f = LikelihoodField::create(*grid, fo);
      if (!f) return f.error();
      field = std::make_shared<const LikelihoodField>(std::move(*f));
    }
  }

  SuperimposeOptions so = options.superimpose;
  so.mode = mode;
  if (rec->hasCalibration) {
    auto cal = readCalibrationJson(rec->dir / "calibration.json");
    if (cal && !cal->lasers.empty()) so.laserHeight = cal->lasers.front().mount.translation().z;
  }
  Superimposer superimposer(so, field);
  VoxelMap voxels(options.voxels);
  FloorDetectorOptions floorOptions = options.floor;
  // The camera's up direction from its mount: the base's +z seen from the camera.
  if (rec->hasCalibration) floorOptions.expectedUp = rec->cameraMount.inverse().rotate({0.0, 0.0, 1.0});

  std::vector<FrameState> states(report.frames);
  std::size_t next = 0;  // relative to `first`

  DepthFramePool depthPool;
  auto prepare = [&](std::size_t rel, StageTimes& t) -> core::Result<Prepared> {
    const RecordingFrame& f = rec->frames[at(rel)];
    auto t0 = Clock::now();
    auto loaded = loadFrame(*rec, f);
    auto t1 = Clock::now();
    t.load += seconds(t0, t1);
    if (!loaded) return loaded.error();
    Prepared p;
    p.loaded = std::move(*loaded);
    p.depth = depthPool.take();
    prepareDepthFrame(p.loaded.depth, rec->intrinsics, options.depth, p.depth);
    auto t2 = Clock::now();
    t.prepare += seconds(t1, t2);
    if (p.depth.usableCount == 0) return core::fail("{}: {}: no usable depth", kFn, f.depth.string());
    p.features = extractFeatures(p.loaded.rgb, p.depth, so.features);
    t.features += seconds(t2, Clock::now());
    return p;
  };

  // --- resume from the checkpoint ---
  const fs::path checkpointDir = outDir / "checkpoint";
  std::error_code ec;
  fs::create_directories(checkpointDir, ec);
  if (ec) return core::fail("{}: {}: {}", kFn, checkpointDir.string(), ec.message());
  const fs::path statePath = checkpointDir / "state.json";
  if (options.resume && fs::exists(statePath)) {
    nlohmann::json st;
    try {
      std::ifstream in(statePath);
      st = nlohmann::json::parse(in);
      if (st.at("version").get<int>() != kCheckpointVersion || st.at("first").get<std::size_t>() != first || st.value("stride", std::size_t{1}) != stride ||
          st.at("frames").get<std::size_t>() != report.frames || st.at("mode").get<std::string>() != report.mode)
        return core::fail("{}: {}: checkpoint is for another run (frames, mode or version differ); remove it or run "
                          "without --resume",
                          kFn, statePath.string());
      next = st.at("next").get<std::size_t>();
      for (const auto& [k, v] : st.at("states").items()) {
        const std::size_t i = std::stoul(k);
        if (i >= states.size()) continue;
        if (v.is_string())
          states[i].skipped = v.get<std::string>();
        else
          states[i].pose = poseFromJson(v);
      }
      std::optional<core::Pose> prev, lastPose;
      if (!st.at("previous").is_null()) prev = poseFromJson(st.at("previous"));
      if (!st.at("last").is_null()) lastPose = poseFromJson(st.at("last"));
      StageTimes scratch;
      for (std::size_t k : st.at("keyframes").get<std::vector<std::size_t>>()) {
        if (k >= states.size() || !states[k].pose) continue;
        auto p = prepare(k, scratch);
        if (!p) return core::fail("{}: resuming: keyframe {}: {}", kFn, k, p.message());
        superimposer.addKeyframe(at(k), p->depth, p->features, *states[k].pose);
      }
      superimposer.setHistory(prev, lastPose);
      report.noFloor = st.at("no_floor").get<std::size_t>();
      report.keyframes = st.at("keyframe_count").get<std::size_t>();
      for (const auto& [k, v] : st.at("guess_sources").items()) report.guessSources[k] = v.get<std::size_t>();
    } catch (const std::exception& e) {
      return core::fail("{}: {}: unreadable checkpoint: {}", kFn, statePath.string(), e.what());
    }
    if (core::Status s = voxels.load(checkpointDir / "voxels.bin"); !s) return s.error();
    report.resumed = true;
    spdlog::info("map: resumed at frame {} of {}", next, report.frames);
  }

  auto writeCheckpoint = [&]() -> core::Status {
    nlohmann::json st;
    st["version"] = kCheckpointVersion;
    st["first"] = first;
    st["stride"] = stride;
    st["frames"] = report.frames;
    st["mode"] = report.mode;
    st["next"] = next;
    nlohmann::json sj = nlohmann::json::object();
    for (std::size_t i = 0; i < next; ++i)
      sj[std::to_string(i)] = states[i].pose ? poseJson(*states[i].pose) : nlohmann::json(states[i].skipped);
    st["states"] = sj;
    std::vector<std::size_t> kf;
    for (std::size_t k : superimposer.keyframeIndices()) kf.push_back((k - first) / stride);
    st["keyframes"] = kf;
    st["previous"] = superimposer.previousPose() ? poseJson(*superimposer.previousPose()) : nlohmann::json();
    st["last"] = superimposer.lastPose() ? poseJson(*superimposer.lastPose()) : nlohmann::json();
    st["no_floor"] = report.noFloor;
    st["keyframe_count"] = report.keyframes;
    st["guess_sources"] = report.guessSources;
    // The voxels first: a state.json always refers to voxels at least as new as itself... and the
    // frames after `next` are re-integrated on resume, so both must be written for the same `next`.
    if (core::Status s = voxels.save(checkpointDir / "voxels.bin.next"); !s) return s;
    if (core::Status s = writeText(checkpointDir / "state.json.next", st.dump()); !s) return s;
    std::error_code e;
    fs::rename(checkpointDir / "voxels.bin.next", checkpointDir / "voxels.bin", e);
    if (!e) fs::rename(checkpointDir / "state.json.next", statePath, e);
    if (e) return core::fail("{}: {}: {}", kFn, checkpointDir.string(), e.message());
    return {};
  };

  // --- the frames ---
  progress.begin("map: superimposing frames", report.frames);
  progress.set(next);
  auto skip = [&](std::size_t rel, const std::string& reason, const std::string& message) {
    states[rel].skipped = reason;
    if (report.warnings.size() < 20) report.warnings.push_back(message);
    spdlog::warn("map: frame {} skipped: {}", at(rel), message);
  };
  // Decoding and preparing the next frames (PNG decode, points and normals, ORB) runs on worker
  // threads while frame k is superimposed and fused: two frames ahead, so that the decoding chain
  // (as long as the superimposition) never waits for a core while the other stages run. The
  // preparation is a pure function of the frame, so the map does not depend on the overlap.
  constexpr std::size_t kPrefetchAhead = 2;
  struct Prefetch {
    std::size_t rel = 0;
    StageTimes times;
    std::future<core::Result<Prepared>> result;
  };
  std::deque<Prefetch> prefetch;  // (a deque keeps its elements in place: the workers write `times`)
  std::future<double> fusing;  // seconds spent fusing the previous frame
  auto waitFuse = [&]() {
    if (fusing.valid()) report.times.fuse += fusing.get();
  };
  const auto loopStart = Clock::now();
  const std::size_t loopFirst = next;
  auto startPrefetch = [&](std::size_t rel) {
    prefetch.emplace_back();
    Prefetch* pf = &prefetch.back();
    pf->rel = rel;
    pf->result = std::async(std::launch::async, [&prepare, rel, pf]() { return prepare(rel, pf->times); });
  };
  for (; next < report.frames; ++next) {
    if (progress.cancelled()) break;
    const std::size_t rel = next;
    const RecordingFrame& f = rec->frames[at(rel)];
    std::optional<core::Result<Prepared>> prepared;
    if (!prefetch.empty() && prefetch.front().rel == rel) {
      prepared.emplace(prefetch.front().result.get());
      report.times.load += prefetch.front().times.load;
      report.times.prepare += prefetch.front().times.prepare;
      report.times.features += prefetch.front().times.features;
      prefetch.pop_front();
    } else {
      prefetch.clear();  // (waits for stale ones)
      prepared.emplace(prepare(rel, report.times));
    }
    for (std::size_t ahead = prefetch.empty() ? rel + 1 : prefetch.back().rel + 1;
         prefetch.size() < kPrefetchAhead && ahead < report.frames; ++ahead)
      startPrefetch(ahead);
    auto& p = *prepared;
    if (!p) {
      const std::string m = p.message();
      skip(rel, m.find("no usable depth") != std::string::npos ? "no depth"
               : m.find("size") != std::string::npos       ? "size mismatch"
                                                            : "unreadable",
           m);
      progress.set(next + 1);
      continue;
    }
    std::optional<FloorPlane> floor;
    if (mode == SuperimposeMode::Robot) {
      auto t0 = Clock::now();
      FloorDetectorOptions fo = floorOptions;
      fo.seed = floorOptions.seed + at(rel);
      if (rec->hasCalibration && f.cameraTilt) fo.expectedUp = rec->mountAt(f).inverse().rotate({0.0, 0.0, 1.0});
      auto fl = detectFloor(p->depth, fo);
      report.times.floor += seconds(t0, Clock::now());
      if (fl)
        floor = *fl;
      else
        ++report.noFloor;
    }
    std::optional<core::Pose> prior;
    if (mode == SuperimposeMode::Robot && f.odometryBase) prior = *f.odometryBase * rec->mountAt(f);
    auto t0 = Clock::now();
    auto r = superimposer.add(at(rel), p->depth, p->features, prior, floor, f.cameraTilt.has_value());
    report.times.superimpose += seconds(t0, Clock::now());
    if (!r) {
      skip(rel, "failed match", r.message());
      progress.set(next + 1);
      continue;
    }
    spdlog::debug("map: frame {} ({}): guess {}, {} feature matches / {} inliers, {} point + {} grid pairs, {} iterations, "
                  "rms feature {:.4f} point {:.4f} grid {:.4f}, moved {:.3f} m / {:.2f} deg from the guess{}",
                  at(rel), f.timestamp, r->guessSource, r->featureMatches, r->featureInliers, r->pointPairs, r->mapPairs,
                  r->iterations, r->rmsFeature, r->rmsPoint, r->rmsMap,
                  core::Pose::translationDistance(r->worldFromCamera, r->initialGuess),
                  glm::degrees(core::Pose::rotationAngle(r->worldFromCamera, r->initialGuess)), r->keyframe ? ", keyframe" : "");
    ++report.guessSources[r->guessSource];
    if (r->keyframe) ++report.keyframes;
    states[rel].pose = r->worldFromCamera;
    // Fusion runs beside the next frame's superimposition (which never reads the voxel map); one
    // fusion at a time keeps the integration order, so the map is the same as a sequential run's.
    waitFuse();
    auto frameData = std::make_shared<Prepared>(std::move(*p));
    const core::Pose pose = r->worldFromCamera;
    fusing = std::async(std::launch::async, [&voxels, &depthPool, frameData, pose]() {
      const auto t = Clock::now();
      voxels.integrate(frameData->depth, frameData->loaded.rgb, pose);
      const double s = seconds(t, Clock::now());
      depthPool.give(std::move(frameData->depth));
      return s;
    });
    progress.set(next + 1);
    if (options.checkpointEvery && (next + 1) % options.checkpointEvery == 0 && next + 1 < report.frames) {
      waitFuse();
      ++next;  // the checkpoint records frames [0, next) as done
      if (core::Status s = writeCheckpoint(); !s) return s.error();
      --next;
    }
  }
  prefetch.clear();
  waitFuse();
  report.frameLoopSeconds = seconds(loopStart, Clock::now());
  if (progress.cancelled()) {
    if (core::Status s = writeCheckpoint(); !s) return s.error();
    progress.end();
    return core::fail("{}: cancelled after {} of {} frames; resume with --resume (checkpoint in {})", kFn, next,
                      report.frames, checkpointDir.string());
  }
  progress.end();

  // --- counts ---
  for (const FrameState& s : states) {
    if (s.pose)
      ++report.used;
    else
      ++report.skipped[s.skipped];
  }
  if (report.used == 0)
    return core::fail("{}: {}: no usable frame (skipped: {})", kFn, recordingDir.string(),
                      nlohmann::json(report.skipped).dump());

  // --- the bundle ---
  core::PointCloud cloud = voxels.extract();
  report.points = cloud.size();
  report.colours.fromRgbd = cloud.size();
  if (!rec->panoramas.empty() && rec->hasCalibration && options.panoramas.enabled) {
    // Panorama poses from the superimposed trajectory at their timestamps (interpolated between
    // the two nearest superimposed frames), through the camera and panorama mounts.
    std::vector<std::pair<double, core::Pose>> traj;
    for (std::size_t i = 0; i < states.size(); ++i)
      if (states[i].pose) traj.emplace_back(rec->frames[at(i)].timestamp, *states[i].pose);
    std::size_t outside = 0;
    std::vector<PanoramaView> views = panoramaViews(*rec, traj, &outside);
    if (outside) report.warnings.push_back(std::to_string(outside) + " panoramas outside the superimposed trajectory");
    PanoramaColourOptions po = options.panoramas;
    po.pointSize = options.voxels.voxelSize;
    const auto c0 = Clock::now();
    auto colours = colourFromPanoramas(cloud, views, po, progress);
    if (!colours) {
      if (core::Status s = writeCheckpoint(); !s) return s.error();
      return colours.error();
    }
    report.colourSeconds = seconds(c0, Clock::now());
    report.colours = *colours;
    for (const std::string& w : colours->warnings)
      if (report.warnings.size() < 40) report.warnings.push_back(w);
  }
  if (core::Status s = io::writePly(cloud, outDir / "cloud.ply"); !s) return s.error();
  std::vector<io::TumPose> trajectory;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (states[i].pose) trajectory.push_back({rec->frames[at(i)].timestamp, *states[i].pose});
  if (core::Status s = io::writeTumTrajectory(outDir / "trajectory.txt", trajectory); !s) return s.error();
  if (grid)
    if (core::Status s = io::writeMapYaml(*grid, outDir / "grid.yaml"); !s) return s.error();

  // Laser-height agreement with the grid (the paper's Fig. 7 check).
  if (grid && mode == SuperimposeMode::Robot) {
    std::size_t band = 0, onWall = 0;
    for (const glm::vec3& p : cloud.positions) {
      if (std::abs(p.z - so.laserHeight) > so.laserBand) continue;
      ++band;
      int cx, cy;
      if (!grid->worldToCell({p.x, p.y}, cx, cy)) continue;
      bool hit = false;
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dx = -1; dx <= 1 && !hit; ++dx)
          hit = grid->contains(cx + dx, cy + dy) && grid->state(cx + dx, cy + dy) == core::CellState::Occupied;
      onWall += hit;
    }
    if (band > 0) report.laserHeightOnOccupied = static_cast<double>(onWall) / band;
  }

  // ATE against the recording's ground truth.
  if (rec->hasGroundTruth) {
    auto gt = io::readTumTrajectory(rec->dir / "groundtruth.txt");
    if (gt) {
      auto ate = evaluateAte(trajectory, *gt);
      if (ate) {
        report.ateRmse = ate->translation.rmse;
        // Unaligned is meaningful only in robot mode (map frame = ground truth's frame); a hand-held
        // map starts in its first camera's frame.
        if (ate->hasUnaligned && mode == SuperimposeMode::Robot) report.ateRmseUnaligned = ate->unaligned.rmse;
        report.atePairs = ate->pairs;
      } else {
        report.warnings.push_back("ATE not computed: " + ate.message());
      }
    }
  }

  report.completed = true;
  report.wallSeconds = seconds(wallStart, Clock::now());
  nlohmann::json rj;
  rj["mode"] = report.mode;
  rj["intrinsics_source"] = report.intrinsicsSource;
  rj["frames"] = {{"total", report.frames}, {"used", report.used}, {"skipped", report.skipped},
                  {"no_floor", report.noFloor}, {"keyframes", report.keyframes}, {"guess", report.guessSources}};
  rj["timings"] = timesJson(report.times, report.frames);
  rj["wall_s"] = report.wallSeconds;
  rj["frame_loop_s"] = report.frameLoopSeconds;
  if (report.frameLoopSeconds > 0)
    rj["frames_per_s"] = static_cast<double>(report.frames - loopFirst) / report.frameLoopSeconds;
  rj["points"] = report.points;
  rj["colour"] = {{"from_panorama", report.colours.fromPanorama}, {"from_rgbd", report.colours.fromRgbd},
                  {"panoramas_used", report.colours.panoramasUsed}, {"seconds", report.colourSeconds}};
  rj["resumed"] = report.resumed;
  if (report.laserHeightOnOccupied) rj["laser_height_on_occupied"] = *report.laserHeightOnOccupied;
  if (report.ateRmse) {
    rj["ate"] = {{"rmse_m", *report.ateRmse}, {"pairs", report.atePairs}};
    if (report.ateRmseUnaligned) rj["ate"]["rmse_unaligned_m"] = *report.ateRmseUnaligned;
  }
  rj["warnings"] = report.warnings;
  if (core::Status s = writeText(outDir / "report.json", rj.dump(2) + "\n"); !s) return s.error();

  nlohmann::json mj;
  mj["version"] = 1;
  mj["units"] = "m";
  mj["z_up"] = true;
  mj["frame"] = mode == SuperimposeMode::Robot ? "grid map world frame (grid.yaml origin's frame)"
                                               : "first camera frame (hand-held)";
  mj["source"] = fs::absolute(recordingDir).lexically_normal().string();
  mj["mode"] = report.mode;
  mj["voxel_size_m"] = options.voxels.voxelSize;
  mj["files"] = {{"cloud", "cloud.ply"}, {"trajectory", "trajectory.txt"}, {"report", "report.json"}};
  if (grid) mj["files"]["grid"] = "grid.yaml";
  mj["points"] = report.points;
  mj["colour_sources"] = {{"panorama", report.colours.fromPanorama}, {"rgbd", report.colours.fromRgbd},
                          {"panoramas_used", report.colours.panoramasUsed}};
  mj["parameters"] = {{"point_budget", so.pointBudget},       {"map_budget", so.mapBudget},
                      {"weights", {so.featureWeight, so.mapWeight, so.pointWeight}},
                      {"window", so.window},                   {"targets", so.targets},
                      {"features", "ORB"},                     {"floor_ransac", {{"samples", floorOptions.samples},
                                                                                 {"iterations", floorOptions.iterations}}}};
  mj["timings"] = timesJson(report.times, report.frames);
  if (core::Status s = writeText(outDir / "map.json", mj.dump(2) + "\n"); !s) return s.error();
  fs::remove_all(checkpointDir, ec);
  return report;
}

}  // namespace bsvr::mapping
