#include "bsvr/mapping/capture/CaptureSession.h"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>

#include "bsvr/core/Log.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/mapping/capture/RecordingWriter.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/grid/PlanarPose.h"
#include "bsvr/mapping/grid/ScanMatcher.h"
#include "bsvr/mapping/route/Coverage.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteImage.h"
#include "bsvr/mapping/route/RouteJson.h"

namespace bsvr::mapping {
namespace fs = std::filesystem;

namespace {
constexpr std::string_view kFn = "mapping::runCapture()";

core::Pose planar(const core::Pose& p) { return core::Pose::fromXYYaw(p.translation().x, p.translation().y, p.yaw()); }
glm::dvec2 xy(const core::Pose& p) { return {p.translation().x, p.translation().y}; }

// Pose error statistics against the platform's truth, where it has one.
class ErrorTracker {
 public:
  void add(const core::Pose& estimate, const std::optional<core::Pose>& truth, bool matched) {
    ++m_stats.updates;
    if (matched) ++m_stats.matched;
    if (!truth) return;
    m_stats.haveTruth = true;
    const double e = glm::length(xy(estimate) - xy(*truth));
    const double yaw = std::abs(wrapAngle(estimate.yaw() - truth->yaw())) * 180.0 / glm::pi<double>();
    m_sumSq += e * e;
    m_sumYawSq += yaw * yaw;
    ++m_n;
    m_stats.maxPosition = std::max(m_stats.maxPosition, e);
    m_stats.maxYawDeg = std::max(m_stats.maxYawDeg, yaw);
  }
  LocalizationStats stats() const {
    LocalizationStats s = m_stats;
    if (m_n > 0) {
      s.rmsPosition = std::sqrt(m_sumSq / m_n);
      s.rmsYawDeg = std::sqrt(m_sumYawSq / m_n);
    }
    return s;
  }

 private:
  LocalizationStats m_stats;
  double m_sumSq = 0.0, m_sumYawSq = 0.0;
  std::size_t m_n = 0;
};

nlohmann::json statsJson(const LocalizationStats& s) {
  nlohmann::json j = {{"updates", s.updates}, {"scan_matched", s.matched}};
  if (s.haveTruth)
    j.update({{"rms_position_m", s.rmsPosition}, {"max_position_m", s.maxPosition}, {"rms_yaw_deg", s.rmsYawDeg},
              {"max_yaw_deg", s.maxYawDeg}});
  return j;
}

core::Status writeManifest(const fs::path& dir, const CaptureOptions& o, const CaptureSummary& s) {
  nlohmann::json j;
  j["version"] = 1;
  j["software"] = o.software;
  j["seed"] = o.seed;
  j["completed"] = s.completed;
  j["layout"] = "TUM RGB-D (rgb.txt, depth.txt, groundtruth.txt) + odometry.txt, robot_groundtruth.txt, scans.txt, "
                "panoramas.txt, camera_tilt.txt (tilt unit), calibration.json, grid.pgm/.yaml, route.json";
  j["rates_hz"] = {{"control", o.controlHz}, {"scan", o.scanHz}, {"rgbd", o.rgbdHz}};
  j["panorama_every_m"] = o.panoramaEveryMetres;
  j["camera_nod"] = {{"enabled", o.nod.enabled}, {"low_deg", glm::degrees(o.nod.low)},
                     {"high_deg", glm::degrees(o.nod.high)}, {"period_s", o.nod.period}};
  j["exploration"] = {{"explored", s.explored}, {"seconds", s.explorationSeconds}, {"distance_m", s.explorationDistance},
                      {"frontier_goals", s.frontierGoals}, {"pose_error", statsJson(s.slam)}};
  j["route"] = {{"nodes", s.routeNodes}, {"A", s.routeA}, {"B", s.routeB}, {"C", s.routeC},
                {"length_m", s.routeLength}, {"coverage", s.coverage}};
  j["capture"] = {{"seconds", s.captureSeconds}, {"distance_m", s.capturedDistance}, {"rgbd_frames", s.rgbdFrames},
                  {"panoramas", s.panoramas}, {"scans", s.scans}, {"localization", statsJson(s.localization)},
                  {"wall_seconds", s.captureWallSeconds}};
  j["wall_seconds"] = s.wallSeconds;
  const fs::path tmp = dir / "recording.json.tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) return core::fail("{}: {}: write failed", kFn, tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, dir / "recording.json", ec);
  if (ec) return core::fail("{}: {}: {}", kFn, (dir / "recording.json").string(), ec.message());
  return {};
}

// Drives the platform one control step and keeps the estimate up to date with odometry.
struct Driver {
  core::RobotPlatform& robot;
  double dt;
  core::Pose estimate;
  core::Pose lastOdometry;
  double distance = 0.0;  // travelled by the estimate, metres

  void step(const DriveCommand& cmd) {
    robot.drive(cmd.v, cmd.omega, dt);
    const core::Pose odo = robot.odometry();
    const core::Pose next = planar(estimate * (lastOdometry.inverse() * odo));
    distance += glm::length(xy(next) - xy(estimate));
    estimate = next;
    lastOdometry = odo;
  }
};

}  // namespace

core::Result<CaptureSummary> runCapture(core::RobotPlatform& robot, const CaptureOptions& o, const fs::path& outDir,
                                        core::Progress& progress) {
  const auto wallStart = std::chrono::steady_clock::now();
  if (!(o.controlHz > 0 && o.scanHz > 0 && o.rgbdHz > 0 && o.scanHz <= o.controlHz && o.rgbdHz <= o.controlHz))
    return core::fail("{}: rates must be positive with scan and RGB-D rates at most the control rate", kFn);
  if (o.priorMap && o.priorMap->counts().occupied == 0)
    return core::fail("{}: the prior map has no occupied cell to localise against", kFn);
  auto writerResult = RecordingWriter::create(outDir);
  if (!writerResult) return writerResult.error();
  RecordingWriter& writer = **writerResult;
  const core::PlatformCalibration& cal = robot.calibration();
  if (core::Status s = writer.writeCalibration(cal); !s) return s.error();

  CaptureSummary summary;
  FollowerOptions follow = o.follower;
  follow.maxSpeed = std::min(follow.maxSpeed, cal.maxSpeed);
  follow.maxTurnRate = std::min(follow.maxTurnRate, cal.maxTurnRate);
  const double dt = 1.0 / o.controlHz;
  const int scanEvery = std::max(1, static_cast<int>(std::lround(o.controlHz / o.scanHz)));
  const int rgbdEvery = std::max(1, static_cast<int>(std::lround(o.controlHz / o.rgbdHz)));
  Driver driver{robot, dt, planar(o.initialPose), robot.odometry()};

  // --- 1. exploration with online mapping ---
  if (!o.priorMap) spdlog::info("capture 1/4: exploring (frontiers, online mapping)");
  GridMapper mapper(o.mapping);  // (exhausted goals are kept in `unreachable` below)
  GridMapper matchMapper(o.slam.matchMapping);
  auto matchGrid = [&]() {
    core::OccupancyGrid g = matchMapper.grid();
    g.occupiedThresh = o.slam.matchOccupiedThresh;
    return g;
  };
  auto integrate = [&](const std::vector<core::LaserScan>& scans, const core::Pose& pose) -> core::Status {
    for (const core::LaserScan& s : scans) {
      if (core::Status st = mapper.integrate(s, pose); !st) return st;
      if (core::Status st = matchMapper.integrate(s, pose); !st) return st;
    }
    return {};
  };
  // The first scans are taken standing still: several of them make the first walls sharp.
  core::Pose lastIntegrated = driver.estimate;
  if (!o.priorMap)
    for (int k = 0; k < 3; ++k)
      if (core::Status st = integrate(robot.scan(), driver.estimate); !st) return st.error();
  ErrorTracker slamError;
  std::shared_ptr<const LikelihoodField> field;
  double fieldTime = -1e9;
  const double exploreStart = robot.time();
  double lastMatchTime = robot.time();
  std::vector<glm::dvec2> unreachable;
  long tick = 0;
  ScanMatcherOptions slamMatcher = o.localization.matcher;
  slamMatcher.minInlierShare = o.slam.minInlierShare;
  slamMatcher.minInliers = o.slam.minInliers;
  auto scanStep = [&]() -> core::Status {
    const std::vector<core::LaserScan> scans = robot.scan();
    if (robot.time() - fieldTime >= o.mapRefreshSeconds) {
      auto f = o.slam.matchMapping.trackHitMeans
                   ? LikelihoodField::create(matchGrid(), matchMapper.hitMeans(), o.localization.field)
                   : LikelihoodField::create(matchGrid(), o.localization.field);
      if (f) field = std::make_shared<const LikelihoodField>(std::move(*f));
      fieldTime = robot.time();
    }
    bool matched = false;
    double matchShare = 0.0;
    if (field) {
      ScanMatcher matcher(field, slamMatcher);
      auto m = matcher.match(scans, driver.estimate);
      if (m) matchShare = m->inlierShare;
      if (m && glm::length(xy(m->pose) - xy(driver.estimate)) <= o.localization.maxMatchCorrection &&
          std::abs(wrapAngle(m->pose.yaw() - driver.estimate.yaw())) <= o.localization.maxMatchCorrectionYaw) {
        driver.estimate = planar(m->pose);
        matched = true;
        lastMatchTime = robot.time();
      }
    }
    const bool moved = glm::length(xy(driver.estimate) - xy(lastIntegrated)) >= o.slam.integrateDistance ||
                       std::abs(wrapAngle(driver.estimate.yaw() - lastIntegrated.yaw())) >= o.slam.integrateYaw;
    if (moved && (matched || robot.time() - lastMatchTime > o.slam.maxUnmatchedSeconds)) {
      if (core::Status st = integrate(scans, driver.estimate); !st) return st;
      lastIntegrated = driver.estimate;
    }
    slamError.add(driver.estimate, robot.truePose(), matched);
    if (auto t = robot.truePose(); t && spdlog::should_log(spdlog::level::trace))
      spdlog::trace("slam t={:.1f} est=({:.3f},{:.3f},{:.4f}) true=({:.3f},{:.3f},{:.4f}) matched={} inliers={:.2f}", robot.time(),
                   driver.estimate.translation().x, driver.estimate.translation().y, driver.estimate.yaw(),
                   t->translation().x, t->translation().y, t->yaw(), matched, matchShare);
    return {};
  };
  bool explorationDone = o.priorMap.has_value();
  if (!explorationDone) progress.begin("capture: exploring", static_cast<std::size_t>(o.explorationTimeLimit));
  while (!explorationDone) {
    if (progress.cancelled()) break;
    if (robot.time() - exploreStart > o.explorationTimeLimit) {
      spdlog::warn("{}: exploration stopped at its time limit ({:.0f} s); mapping what was seen", kFn,
                   o.explorationTimeLimit);
      break;
    }
    const ClearanceMap clearance(mapper.grid());
    const auto goal = nearestFrontier(clearance, xy(driver.estimate), o.frontier, unreachable);
    if (!goal) {
      explorationDone = true;
      break;
    }
    ++summary.frontierGoals;
    spdlog::debug("frontier goal {} at ({:.2f}, {:.2f}), {:.1f} m away, {} frontier cells", summary.frontierGoals,
                  goal->position.x, goal->position.y, goal->pathLength, goal->frontierCells);
    // Drive to the goal, re-planning on the grown map now and then, until it is reached, its frontier
    // has been seen from the way there (then the next goal is chosen without driving on), or the
    // robot makes no progress.
    PathPlan path = goal->path;
    double legStart = robot.time(), lastCheck = robot.time();
    double bestDistance = glm::length(goal->position - xy(driver.estimate));
    double lastProgress = robot.time();
    std::size_t wp = 0;
    bool reached = false, blocked = false;
    const double lookRadius = o.frontier.viewRadius + 0.3;
    const std::size_t frontierAtStart = frontierCellsNear(mapper.grid(), goal->position, lookRadius);
    while (!progress.cancelled() && robot.time() - exploreStart <= o.explorationTimeLimit) {
      if (wp >= path.waypoints.size()) {
        reached = true;
        break;
      }
      if (robot.time() - lastCheck >= 1.0) {
        lastCheck = robot.time();
        if (frontierCellsNear(mapper.grid(), goal->position, lookRadius) <= frontierAtStart / 5) break;  // seen
        if (robot.time() - legStart >= 5.0) {  // the map has grown: the way may have changed
          legStart = robot.time();
          const ClearanceMap now(mapper.grid());
          auto replanned = planPath(now, xy(driver.estimate), goal->position, o.frontier.clearance);
          if (!replanned) {
            if (now.at(goal->position) < o.frontier.clearance) {
              blocked = true;  // the goal turned out to be too close to something
              break;
            }
          } else {
            path = std::move(*replanned);
            wp = 0;
          }
        }
      }
      const DriveCommand cmd = followStep(driver.estimate, path.waypoints[wp], follow);
      if (cmd.arrived) {
        ++wp;
        continue;
      }
      driver.step(cmd);
      if (++tick % scanEvery == 0)
        if (core::Status s = scanStep(); !s) return s.error();
      const double d = glm::length(goal->position - xy(driver.estimate));
      if (d < bestDistance - 0.05) {
        bestDistance = d;
        lastProgress = robot.time();
      }
      if (robot.time() - lastProgress > 6.0) {  // stuck (bumper, a wall the map did not show yet)
        blocked = true;
        break;
      }
      progress.set(static_cast<std::size_t>(std::min(robot.time() - exploreStart, o.explorationTimeLimit)));
    }
    // A goal reached has shown what can be seen from there (a frontier left near it is a gap the
    // lasers cannot close, e.g. a grazed wall cell); a goal the robot could not get to is skipped too.
    if (reached || blocked) unreachable.push_back(goal->position);
  }
  if (progress.cancelled()) return core::fail("{}: cancelled during exploration; {} holds no frames", kFn, outDir.string());
  summary.explorationSeconds = robot.time() - exploreStart;
  summary.explorationDistance = driver.distance;
  summary.slam = slamError.stats();
  summary.explored = !o.priorMap;
  if (summary.explored) progress.end();

  // --- 2. the grid ---
  const core::OccupancyGrid map = o.priorMap ? *o.priorMap : mapper.grid();
  if (core::Status s = io::writeMapYaml(map, outDir / "grid.yaml"); !s) return s.error();
  const auto counts = map.counts();
  if (o.priorMap)
    spdlog::info("capture 2/4: prior grid {}x{} cells ({} free, {} occupied), exploration skipped", map.width(),
                 map.height(), counts.free, counts.occupied);
  else
    spdlog::info("capture 2/4: grid {}x{} cells ({} free, {} occupied) after {:.0f} s, {:.1f} m, {} frontier goals",
                 map.width(), map.height(), counts.free, counts.occupied, summary.explorationSeconds,
                 summary.explorationDistance, summary.frontierGoals);

  // --- 3. route ---
  core::SilentProgress routeProgress;
  auto graph = buildRouteGraph(map, o.route, routeProgress);
  if (!graph) return graph.error();
  spdlog::debug("route from ({:.3f}, {:.3f})", driver.estimate.translation().x, driver.estimate.translation().y);
  // Exploration may end nearer a wall than the route's robot radius (the follower's tolerance); the
  // route then starts from the nearest spot with room, which the follower drives to first.
  glm::dvec2 routeStart = xy(driver.estimate);
  {
    const ClearanceMap room(map);
    const double need = o.route.robotRadius + 0.05;
    int cx, cy;
    if (room.at(routeStart) < need && map.worldToCell(routeStart, cx, cy)) {
      const int r = static_cast<int>(std::ceil(1.0 / map.resolution()));
      double best = std::numeric_limits<double>::infinity();
      for (int y = cy - r; y <= cy + r; ++y)
        for (int x = cx - r; x <= cx + r; ++x) {
          if (!map.contains(x, y) || room.at(x, y) < need) continue;
          const double d = glm::length(map.cellCentre(x, y) - xy(driver.estimate));
          if (d < best) {
            best = d;
            routeStart = map.cellCentre(x, y);
          }
        }
    }
  }
  auto route = planRoute(*graph, map, routeStart, o.route);
  if (!route) return route.error();
  if (core::Status s = writeRouteJson(*graph, *route, outDir / "route.json"); !s) return s.error();
  if (core::Status s = io::writePng(drawRoute(map, *graph, *route), outDir / "route.png"); !s) return s.error();
  const CoverageResult coverage = computeCoverage(map, *route, o.route);
  summary.routeNodes = route->nodes.size();
  summary.routeA = graph->count(RouteNodeType::A);
  summary.routeB = graph->count(RouteNodeType::B);
  summary.routeC = graph->count(RouteNodeType::C);
  summary.routeLength = route->length;
  summary.coverage = coverage.ratio;
  spdlog::info("capture 3/4: route of {} stops, {:.1f} m (reverse pass included), camera coverage {:.1f} %",
               route->nodes.size(), route->length, 100.0 * coverage.ratio);

  // --- 4. localise and follow the route, recording ---
  LocalizerOptions lo = o.localization;
  lo.filter.seed = o.seed;
  // Localised against the sharp matching map (same frame and extent rules as the written grid), or
  // the prior map as it is.
  auto localizer = o.priorMap                         ? Localizer::create(*o.priorMap, boundaryHitMeans(*o.priorMap), lo)
                   : o.slam.matchMapping.trackHitMeans ? Localizer::create(matchGrid(), matchMapper.hitMeans(), lo)
                                                       : Localizer::create(matchGrid(), lo);
  if (!localizer) return localizer.error();
  localizer->initialize(driver.estimate, diagonalCovariance(0.05, 0.05, 0.03));
  (void)localizer->update(robot.odometry(), robot.scan());  // records the odometry origin
  ErrorTracker locError;
  const auto captureWallStart = std::chrono::steady_clock::now();
  const double captureStart = robot.time();
  const double captureDistanceStart = driver.distance;
  double lastPanoramaAt = -1e9;  // driver.distance at the last panorama
  // The nod: a triangle wave between low and high, starting at low.
  const bool nodding = o.nod.enabled && cal.rgbdTilt.present && o.nod.period > 0 && o.nod.high > o.nod.low;
  auto nodTilt = [&](double t) {
    const double phase = std::fmod(t / o.nod.period, 1.0);
    const double up = phase < 0.5 ? 2.0 * phase : 2.0 * (1.0 - phase);
    return o.nod.low + (o.nod.high - o.nod.low) * up;
  };
  if (nodding)
    spdlog::info("capture: nodding the RGB-D camera between {:.0f} and {:.0f} degrees every {:.1f} s",
                 glm::degrees(o.nod.low), glm::degrees(o.nod.high), o.nod.period);
  auto takePanorama = [&]() -> core::Status {
    auto pano = robot.capturePanorama();
    if (!pano) return pano.error();
    if (core::Status s = writer.addPanorama(*pano, driver.estimate); !s) return s;
    lastPanoramaAt = driver.distance;
    return {};
  };
  progress.begin("capture: following the route", route->positions.size());
  bool stopped = false;
  tick = 0;
  for (std::size_t i = 0; i < route->positions.size() && !stopped; ++i) {
    double lastProgress = robot.time();
    double best = glm::length(route->positions[i] - xy(driver.estimate));
    while (true) {
      if (progress.cancelled() || (o.captureTimeLimit > 0 && robot.time() - captureStart >= o.captureTimeLimit)) {
        stopped = true;
        break;
      }
      const DriveCommand cmd = followStep(driver.estimate, route->positions[i], follow);
      if (cmd.arrived) break;
      if (nodding) robot.setCameraTilt(nodTilt(robot.time() - captureStart));
      driver.step(cmd);
      ++tick;
      if (tick % scanEvery == 0) {
        const std::vector<core::LaserScan> scans = robot.scan();
        auto est = localizer->update(robot.odometry(), scans);
        if (!est) return est.error();
        driver.estimate = planar(est->pose);
        locError.add(driver.estimate, robot.truePose(), est->scanMatched);
        for (const core::LaserScan& s : scans)
          if (core::Status st = writer.addScan(s); !st) return st.error();
        summary.scans += scans.size();
      }
      if (tick % rgbdEvery == 0) {
        auto frame = robot.captureRgbd();
        if (!frame) return frame.error();
        if (core::Status s = writer.addRgbd(*frame, driver.estimate, robot.truePose(), cal.rgbdMount,
                                            cal.depthUnitsPerMetre, robot.trueCameraTilt());
            !s)
          return s.error();
      }
      if (driver.distance - lastPanoramaAt >= o.panoramaEveryMetres)
        if (core::Status s = takePanorama(); !s) return s.error();
      const double d = glm::length(route->positions[i] - xy(driver.estimate));
      if (d < best - 0.02) {
        best = d;
        lastProgress = robot.time();
      }
      if (robot.time() - lastProgress > 15.0) {
        spdlog::warn("{}: no progress towards route stop {} ({:.2f}, {:.2f}) for 15 s; skipping it", kFn, i,
                     route->positions[i].x, route->positions[i].y);
        break;
      }
    }
    if (!stopped && o.panoramaAtNodes && route->nodes[i] >= 0 && driver.distance - lastPanoramaAt > 0.2)
      if (core::Status s = takePanorama(); !s) return s.error();
    progress.set(i + 1);
  }
  summary.completed = !stopped;
  summary.captureSeconds = robot.time() - captureStart;
  summary.capturedDistance = driver.distance - captureDistanceStart;
  summary.localization = locError.stats();
  summary.rgbdFrames = writer.rgbdFrames();
  summary.panoramas = writer.panoramas();
  summary.captureWallSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - captureWallStart).count();
  summary.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  if (core::Status s = writeManifest(outDir, o, summary); !s) return s.error();
  progress.end();
  spdlog::info("capture 4/4: {} RGB-D frames, {} panoramas, {:.1f} m in {:.0f} s{}", summary.rgbdFrames,
               summary.panoramas, summary.capturedDistance, summary.captureSeconds,
               summary.completed ? "" : " (stopped early)");
  return summary;
}

}  // namespace bsvr::mapping
