#include "bsvr/mapping/markers/MarkerMap.h"

#include <nlohmann/json.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <thread>

#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/io/Tum.h"
#include "bsvr/mapping/mapper/PanoramaColouring.h"
#include "bsvr/mapping/rgbd/Recording.h"

namespace bsvr::mapping {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double wrapDeg(double a) {
  a = std::fmod(a, 360.0);
  if (a <= -180.0) a += 360.0;
  if (a > 180.0) a -= 360.0;
  return a;
}

// Heading of the marker's +x axis in the floor plane (degrees).
double markerYawDeg(const core::Pose& worldFromMarker) {
  const glm::dvec3 x = worldFromMarker.rotate({1, 0, 0});
  return std::atan2(x.y, x.x) / kDeg;
}

double median(std::vector<double> v) {
  BSVR_ASSERT(!v.empty(), "median of nothing");
  const std::size_t n = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), v.end());
  double m = v[n];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n)));
  return m;
}

// The camera pose at time t from a sorted trajectory: interpolated between neighbours less than
// maxGap apart, or the nearest pose within `snap` seconds.
std::optional<core::Pose> poseAt(const std::vector<std::pair<double, core::Pose>>& traj, double t, double maxGap = 1.0,
                                 double snap = 0.02) {
  if (traj.empty()) return std::nullopt;
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const auto& e, double v) { return e.first < v; });
  if (it != traj.end() && std::abs(it->first - t) <= snap) return it->second;
  if (it != traj.begin() && std::abs(std::prev(it)->first - t) <= snap) return std::prev(it)->second;
  if (it == traj.end() || it == traj.begin()) return std::nullopt;
  const auto& a = *std::prev(it);
  const auto& b = *it;
  if (b.first - a.first > maxGap) return std::nullopt;
  return core::Pose::interpolate(a.second, b.second, (t - a.first) / (b.first - a.first));
}

// Places one detection in the map frame (paper V.B), snapped to the floor when asked and possible.
PlacedMarkerObservation place(const MarkerObservation& o, const core::Pose& worldFromBase, const core::Pose& baseFromCamera,
                              MarkerSource source, double timestamp, const MarkerMapOptions& options) {
  PlacedMarkerObservation p;
  p.id = o.id;
  p.source = source;
  p.timestamp = timestamp;
  p.distance = o.distance;
  p.worldFromMarker = composeMarkerPose(worldFromBase, baseFromCamera, o.cameraFromMarker);
  if (options.snapToFloor) {
    auto fit = snapToFloor(o, worldFromBase * baseFromCamera, options.floorZ, options.detector.markerSize);
    const double tilt = std::acos(std::clamp(p.worldFromMarker.rotate({0, 0, 1}).z, -1.0, 1.0)) / kDeg;
    if (fit && tilt <= options.maxFloorTiltDeg) {
      p.worldFromMarker = fit->worldFromMarker;
      p.floorSnapped = true;
    } else {
      p.offFloor = true;
    }
  }
  return p;
}

template <class F>
void parallelFor(std::size_t n, int threads, F&& f) {
  const int t = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < n; i = next++) f(i);
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < t; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
}

}  // namespace

const char* toString(MarkerSource s) {
  switch (s) {
    case MarkerSource::Panorama: return "panorama";
    case MarkerSource::Rgbd: return "rgbd";
    case MarkerSource::Both: return "both";
  }
  return "?";
}

core::Result<MarkerSource> parseMarkerSource(const std::string& text) {
  if (text == "panorama") return MarkerSource::Panorama;
  if (text == "rgbd") return MarkerSource::Rgbd;
  if (text == "both") return MarkerSource::Both;
  return core::fail("mapping::parseMarkerSource(): '{}' is not a marker source (panorama, rgbd or both)", text);
}

std::vector<MarkerEstimate> mergeMarkerObservations(const std::vector<PlacedMarkerObservation>& observations,
                                                    const MarkerMapOptions& options) {
  std::map<int, std::vector<const PlacedMarkerObservation*>> byId;
  for (const auto& o : observations) byId[o.id].push_back(&o);
  std::vector<MarkerEstimate> out;
  for (auto& [id, all] : byId) {
    // Panoramas first: sharp and taken at rest; RGB-D frames only for ids no panorama saw.
    std::vector<const PlacedMarkerObservation*> obs;
    for (const auto* o : all)
      if (o->source == MarkerSource::Panorama) obs.push_back(o);
    if (obs.empty()) obs = all;
    // Robust centre: per-axis median, then the detections within outlierDistance of it (twice, so
    // the second centre is no longer pulled by the outliers).
    std::vector<const PlacedMarkerObservation*> kept = obs;
    glm::dvec3 centre(0.0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<double> xs, ys, zs;
      for (const auto* o : kept) {
        xs.push_back(o->worldFromMarker.translation().x);
        ys.push_back(o->worldFromMarker.translation().y);
        zs.push_back(o->worldFromMarker.translation().z);
      }
      centre = {median(xs), median(ys), median(zs)};
      std::vector<const PlacedMarkerObservation*> next;
      for (const auto* o : obs)
        if (glm::length(o->worldFromMarker.translation() - centre) <= options.outlierDistance) next.push_back(o);
      if (next.empty()) break;
      kept = std::move(next);
    }
    // Yaw outliers (a flipped IPPE solution, a misread corner order) against the circular median.
    {
      std::vector<double> yaws;
      for (const auto* o : kept) yaws.push_back(markerYawDeg(o->worldFromMarker));
      double bestYaw = yaws.front(), bestCost = 1e300;
      for (double c : yaws) {  // the yaw minimising the summed absolute difference (a circular median)
        double cost = 0;
        for (double y : yaws) cost += std::abs(wrapDeg(y - c));
        if (cost < bestCost) bestCost = cost, bestYaw = c;
      }
      std::vector<const PlacedMarkerObservation*> next;
      for (const auto* o : kept)
        if (std::abs(wrapDeg(markerYawDeg(o->worldFromMarker) - bestYaw)) <= 10.0) next.push_back(o);
      if (!next.empty()) kept = std::move(next);
    }
    // Weighted mean: a close camera sees the marker with more pixels, its error grows ~ distance^2.
    glm::dvec3 pos(0.0);
    glm::dvec2 yawVec(0.0);
    glm::dquat qSum(0, 0, 0, 0);
    double wSum = 0.0, nearest = 1e300;
    std::size_t snapped = 0;
    const glm::dquat q0 = kept.front()->worldFromMarker.rotation();
    for (const auto* o : kept) {
      const double d = std::max(o->distance, 0.5);
      const double w = 1.0 / (d * d);
      pos += w * o->worldFromMarker.translation();
      const double y = markerYawDeg(o->worldFromMarker) * kDeg;
      yawVec += w * glm::dvec2(std::cos(y), std::sin(y));
      glm::dquat q = o->worldFromMarker.rotation();
      if (glm::dot(q, q0) < 0) q = -q;
      qSum += w * q;
      wSum += w;
      nearest = std::min(nearest, o->distance);
      snapped += o->floorSnapped ? 1 : 0;
    }
    pos /= wSum;
    MarkerEstimate e;
    e.id = id;
    e.yawDeg = wrapDeg(std::atan2(yawVec.y, yawVec.x) / kDeg);
    e.floorSnapped = options.snapToFloor && snapped * 2 >= kept.size();
    if (e.floorSnapped) {
      pos.z = options.floorZ;
      e.worldFromMarker = core::Pose::fromXYYaw(pos.x, pos.y, e.yawDeg * kDeg, pos.z);
    } else {
      e.worldFromMarker = core::Pose(glm::normalize(qSum), pos);
    }
    e.position = pos;
    e.source = toString(kept.front()->source);
    e.observations = kept.size();
    e.rejected = obs.size() - kept.size();
    double sq = 0.0, ysq = 0.0;
    for (const auto* o : kept) {
      const glm::dvec3 dd = o->worldFromMarker.translation() - pos;
      sq += glm::dot(dd, dd);
      const double dy = wrapDeg(markerYawDeg(o->worldFromMarker) - e.yawDeg);
      ysq += dy * dy;
    }
    e.spread = std::sqrt(sq / kept.size());
    e.yawSpreadDeg = std::sqrt(ysq / kept.size());
    e.nearestDistance = nearest;
    out.push_back(e);
  }
  return out;
}

core::Result<MarkerMapResult> mapMarkers(const std::filesystem::path& mapDir, const std::filesystem::path& recordingDir,
                                         const MarkerMapOptions& options, core::Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string where = "mapping::mapMarkers()";
  {  // fail early on a bad dictionary or options, not once per image
    core::ImageU8 probe(8, 4, 1, 255);
    auto r = detectInPanorama(probe, options.detector);
    if (!r) return r.error();
  }
  if (!(options.maxRange > 0) || !(options.outlierDistance > 0) || options.rgbdFrameStride == 0)
    return core::fail("{}: options: max range {} m, outlier distance {} m and frame stride {} must be positive", where,
                      options.maxRange, options.outlierDistance, options.rgbdFrameStride);
  auto traj = io::readTumTrajectory(mapDir / "trajectory.txt");
  if (!traj) return core::fail("{}: {}: map bundle trajectory: {}", where, mapDir.string(), traj.message());
  std::vector<std::pair<double, core::Pose>> cameraTraj;
  for (const io::TumPose& p : *traj) cameraTraj.emplace_back(p.timestamp, p.pose);
  std::sort(cameraTraj.begin(), cameraTraj.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (cameraTraj.empty()) return core::fail("{}: {}: trajectory.txt has no poses", where, mapDir.string());
  auto rec = openRecording(recordingDir);
  if (!rec) return rec.error();

  MarkerMapResult result;
  std::mutex mutex;
  std::vector<PlacedMarkerObservation> placed;
  std::set<int> expected(options.expectedIds.begin(), options.expectedIds.end());

  std::vector<PanoramaView> views;
  if (options.source != MarkerSource::Rgbd && !rec->hasCalibration)
    return core::fail("{}: {}: no calibration.json, so the panorama mount is unknown", where, recordingDir.string());
  if (rec->hasCalibration) {
    // Placed even when only RGB-D frames are searched: "seen from some panorama" decides visibility.
    views = panoramaViews(*rec, cameraTraj, &result.panoramasOutside);
    for (const PanoramaView& v : views) result.panoramaCameras.push_back(v.worldFromPanorama.translation());
  }
  if (options.source == MarkerSource::Rgbd) {
    views.clear();
    result.panoramasOutside = 0;
  }
  result.panoramas = views.size();
  std::vector<const RecordingFrame*> frames;
  if (options.source != MarkerSource::Panorama) {
    for (std::size_t i = 0; i < rec->frames.size(); i += options.rgbdFrameStride) frames.push_back(&rec->frames[i]);
  }
  progress.begin("markers", views.size() + frames.size());
  const core::Pose panoMount = rec->panoramaMount;

  parallelFor(views.size(), options.threads, [&](std::size_t i) {
    if (progress.cancelled()) return;
    const PanoramaView& v = views[i];
    auto img = io::readImage(v.image);
    std::vector<PlacedMarkerObservation> mine;
    std::string warning;
    if (!img) {
      warning = fmt::format("panorama {}: {}", v.image.string(), img.message());
    } else {
      auto det = detectInPanorama(*img, options.detector);
      if (!det) {
        warning = fmt::format("panorama {}: {}", v.image.string(), det.message());
      } else {
        // Arc (robot base in the map) = the panorama's pose without the mount.
        const core::Pose worldFromBase = v.worldFromPanorama * panoMount.inverse();
        for (const MarkerObservation& o : *det)
          if (o.distance <= options.maxRange)
            mine.push_back(place(o, worldFromBase, panoMount, MarkerSource::Panorama, v.timestamp, options));
      }
    }
    std::lock_guard lock(mutex);
    if (!warning.empty()) result.warnings.push_back(warning);
    if (!mine.empty()) ++result.panoramasWithMarkers;
    placed.insert(placed.end(), mine.begin(), mine.end());
    progress.step();
  });
  parallelFor(frames.size(), options.threads, [&](std::size_t i) {
    if (progress.cancelled()) return;
    const RecordingFrame& f = *frames[i];
    const std::optional<core::Pose> worldFromCamera = poseAt(cameraTraj, f.timestamp);
    std::vector<PlacedMarkerObservation> mine;
    std::string warning;
    bool counted = false;
    if (worldFromCamera) {
      counted = true;
      auto img = io::readImage(f.rgb);
      if (!img) {
        warning = fmt::format("frame {}: {}", f.rgb.string(), img.message());
      } else {
        auto det = detectInImage(*img, rec->intrinsics, options.detector);
        if (!det) {
          warning = fmt::format("frame {}: {}", f.rgb.string(), det.message());
        } else {
          const core::Pose camMount = rec->mountAt(f);  // at the frame's tilt reading
          const core::Pose worldFromBase = *worldFromCamera * camMount.inverse();
          for (const MarkerObservation& o : *det)
            if (o.distance <= options.maxRange)
              mine.push_back(place(o, worldFromBase, camMount, MarkerSource::Rgbd, f.timestamp, options));
        }
      }
    }
    std::lock_guard lock(mutex);
    if (!warning.empty()) result.warnings.push_back(warning);
    if (counted) ++result.frames;
    if (!mine.empty()) ++result.framesWithMarkers;
    placed.insert(placed.end(), mine.begin(), mine.end());
    progress.step();
  });
  progress.end();
  if (progress.cancelled()) return core::fail("{}: cancelled", where);

  std::sort(placed.begin(), placed.end(), [](const auto& a, const auto& b) {
    return a.timestamp != b.timestamp ? a.timestamp < b.timestamp : a.id < b.id;
  });
  std::sort(result.warnings.begin(), result.warnings.end());
  result.detections = placed.size();
  std::set<int> unknown, offFloorIds;
  std::vector<PlacedMarkerObservation> accepted;
  for (const auto& p : placed) {
    if (p.offFloor) {
      ++result.offFloor;
      offFloorIds.insert(p.id);
      continue;
    }
    if (!expected.empty() && !expected.count(p.id)) {
      unknown.insert(p.id);
      continue;
    }
    accepted.push_back(p);
  }
  result.unknownIds.assign(unknown.begin(), unknown.end());
  if (!unknown.empty()) {
    std::string list;
    for (int id : unknown) list += (list.empty() ? "" : ", ") + std::to_string(id);
    result.warnings.push_back(fmt::format("unknown marker ids (not expected): {}", list));
  }
  if (!offFloorIds.empty()) {
    std::string list;
    for (int id : offFloorIds) list += (list.empty() ? "" : ", ") + std::to_string(id);
    result.warnings.push_back(fmt::format("{} detections not lying on the floor dropped (ids {})", result.offFloor, list));
  }
  result.markers = mergeMarkerObservations(accepted, options);
  result.observationsUsed = std::move(placed);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

core::Result<std::vector<MarkerTruth3D>> readMarkersJson(const std::filesystem::path& path) {
  const std::string where = "mapping::readMarkersJson()";
  std::ifstream in(path);
  if (!in) return core::fail("{}: {}: cannot open", where, path.string());
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    return core::fail("{}: {}: not JSON: {}", where, path.string(), e.what());
  }
  if (!j.is_object() || !j.contains("markers") || !j["markers"].is_array())
    return core::fail("{}: {}: no \"markers\" array", where, path.string());
  std::vector<MarkerTruth3D> out;
  std::set<int> seen;
  for (std::size_t i = 0; i < j["markers"].size(); ++i) {
    const nlohmann::json& m = j["markers"][i];
    try {
      MarkerTruth3D t;
      t.id = m.at("id").get<int>();
      t.dictionary = m.value("dictionary", std::string());
      t.sizeM = m.value("size_m", 0.0);
      const auto& p = m.at("position");
      if (!p.is_array() || p.size() != 3) return core::fail("{}: {}: markers[{}].position: 3 numbers expected", where, path.string(), i);
      t.position = {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
      t.yawDeg = m.at("yaw_deg").get<double>();
      if (!seen.insert(t.id).second) return core::fail("{}: {}: markers[{}]: id {} repeated", where, path.string(), i, t.id);
      out.push_back(t);
    } catch (const std::exception& e) {
      return core::fail("{}: {}: markers[{}]: {}", where, path.string(), i, e.what());
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

MarkerEvaluation evaluateMarkers(const std::vector<MarkerEstimate>& estimates, const std::vector<MarkerTruth3D>& truth,
                                 const std::optional<std::vector<int>>& visibleIds) {
  MarkerEvaluation ev;
  std::map<int, const MarkerEstimate*> byId;
  for (const auto& e : estimates) byId[e.id] = &e;
  std::set<int> visible;
  if (visibleIds) visible.insert(visibleIds->begin(), visibleIds->end());
  std::set<int> truthIds;
  double sqPos = 0.0, sqYaw = 0.0;
  for (const MarkerTruth3D& t : truth) {
    truthIds.insert(t.id);
    MarkerErrorEntry en;
    en.id = t.id;
    en.visible = !visibleIds || visible.count(t.id) > 0;
    if (auto it = byId.find(t.id); it != byId.end()) {
      const MarkerEstimate& e = *it->second;
      en.found = true;
      en.positionError = glm::length(e.position - t.position);
      en.horizontalError = glm::length(glm::dvec2(e.position) - glm::dvec2(t.position));
      en.yawErrorDeg = std::abs(wrapDeg(e.yawDeg - t.yawDeg));
      en.observations = e.observations;
      ++ev.found;
      if (en.visible) ++ev.foundVisible;
      sqPos += en.positionError * en.positionError;
      sqYaw += en.yawErrorDeg * en.yawErrorDeg;
      ev.maxPosition = std::max(ev.maxPosition, en.positionError);
      ev.maxYawDeg = std::max(ev.maxYawDeg, en.yawErrorDeg);
    }
    ev.visible += en.visible ? 1 : 0;
    ev.entries.push_back(en);
  }
  for (const auto& e : estimates)
    if (!truthIds.count(e.id)) ev.falseIds.push_back(e.id);
  ev.total = truth.size();
  if (ev.found > 0) {
    ev.rmsPosition = std::sqrt(sqPos / ev.found);
    ev.rmsYawDeg = std::sqrt(sqYaw / ev.found);
  }
  std::sort(ev.entries.begin(), ev.entries.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return ev;
}

std::vector<int> visibleMarkerIds(const std::vector<MarkerTruth3D>& truth, const std::vector<glm::dvec3>& cameras, double maxRange,
                                  const std::optional<std::filesystem::path>& gridYaml) {
  std::optional<core::OccupancyGrid> grid;
  if (gridYaml) {
    auto g = io::readMapYaml(*gridYaml);
    if (g) grid = std::move(g).value();
  }
  std::vector<int> out;
  for (const MarkerTruth3D& t : truth) {
    bool seen = false;
    for (const glm::dvec3& c : cameras) {
      if (glm::length(t.position - c) > maxRange) continue;
      if (grid) {
        const glm::dvec2 d = glm::dvec2(t.position) - glm::dvec2(c);
        const double len = glm::length(d);
        if (len > 1e-6) {
          const core::GridRayHit hit = core::castRay(*grid, glm::dvec2(c), d / len, len);
          if (hit.hit) continue;
        }
      }
      seen = true;
      break;
    }
    if (seen) out.push_back(t.id);
  }
  return out;
}

}  // namespace bsvr::mapping
