#include "bsvr/mapping/mapper/PanoramaColouring.h"

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <unordered_map>

#include "bsvr/core/Equirectangular.h"
#include "bsvr/io/Image.h"

namespace bsvr::mapping {

core::Result<ColourSources> colourFromPanoramas(core::PointCloud& cloud, const std::vector<PanoramaView>& views,
                                               const PanoramaColourOptions& o, core::Progress& progress) {
  ColourSources sources;
  if (!o.enabled || views.empty() || cloud.empty()) {
    sources.fromRgbd = cloud.size();
    return sources;
  }
  std::vector<glm::u8vec3> colours = cloud.colors;
  colours.resize(cloud.size(), glm::u8vec3(128));
  std::vector<float> best(cloud.size(), std::numeric_limits<float>::infinity());
  const int bw = std::max(16, o.rangeBufferWidth), bh = bw / 2;
  const double pixelAngle = 2.0 * glm::pi<double>() / bw;
  std::vector<float> range(static_cast<std::size_t>(bw) * bh);
  std::vector<std::uint32_t> near;
  // Points bucketed by 1 m cells once, so each panorama visits only the cells within its reach
  // instead of the whole cloud (a building-scale map has tens of millions of points).
  const double cell = 1.0;
  auto key = [](std::int64_t x, std::int64_t y) { return (static_cast<std::uint64_t>(x + (1 << 20)) << 21) | static_cast<std::uint64_t>(y + (1 << 20)); };
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> buckets;
  for (std::uint32_t i = 0; i < cloud.size(); ++i)
    buckets[key(static_cast<std::int64_t>(std::floor(cloud.positions[i].x / cell)),
                static_cast<std::int64_t>(std::floor(cloud.positions[i].y / cell)))]
        .push_back(i);
  progress.begin("map: colouring from panoramas", views.size());
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    if (progress.cancelled()) return core::fail("mapping::colourFromPanoramas(): cancelled");
    const PanoramaView& view = views[vi];
    const core::Pose inv = view.worldFromPanorama.inverse();
    const glm::dvec3 centre = view.worldFromPanorama.translation();
    near.clear();
    const auto reach = static_cast<std::int64_t>(std::ceil(o.maxDistance / cell));
    const auto cx = static_cast<std::int64_t>(std::floor(centre.x / cell)), cy = static_cast<std::int64_t>(std::floor(centre.y / cell));
    for (std::int64_t bx = cx - reach; bx <= cx + reach; ++bx)
      for (std::int64_t by = cy - reach; by <= cy + reach; ++by) {
        auto it = buckets.find(key(bx, by));
        if (it == buckets.end()) continue;
        for (std::uint32_t i : it->second)
          if (glm::length(glm::dvec3(cloud.positions[i]) - centre) < o.maxDistance) near.push_back(i);
      }
    // Ascending point order, as a whole-cloud scan would visit them (the result does not depend on
    // it, but the range buffer's ties are then resolved the same way every time).
    std::sort(near.begin(), near.end());
    if (near.empty()) {
      progress.set(vi + 1);
      continue;
    }
    auto image = io::readImage(view.image);
    if (!image || image->channels < 3 || image->width != 2 * image->height) {
      sources.warnings.push_back(image ? view.image.string() + ": not a 2:1 RGB equirectangular image"
                                       : image.message());
      progress.set(vi + 1);
      continue;
    }
    ++sources.panoramasUsed;
    // The range buffer: every nearby point splatted over the pixels its voxel covers.
    std::fill(range.begin(), range.end(), std::numeric_limits<float>::infinity());
    for (std::uint32_t i : near) {
      const glm::dvec3 d = inv.apply(glm::dvec3(cloud.positions[i]));
      const double r = glm::length(d);
      if (r < 1e-3) continue;
      const glm::dvec2 px = core::equirectPixel(d, bw, bh);
      const int rad = std::min(4, static_cast<int>(std::ceil(0.5 * o.pointSize / (r * pixelAngle))));
      const int cu = static_cast<int>(px.x), cv = static_cast<int>(px.y);
      for (int dv = -rad; dv <= rad; ++dv) {
        const int v = cv + dv;
        if (v < 0 || v >= bh) continue;
        for (int du = -rad; du <= rad; ++du) {
          const int u = ((cu + du) % bw + bw) % bw;
          float& z = range[static_cast<std::size_t>(v) * bw + u];
          z = std::min(z, static_cast<float>(r));
        }
      }
    }
    for (std::uint32_t i : near) {
      const glm::dvec3 d = inv.apply(glm::dvec3(cloud.positions[i]));
      const double r = glm::length(d);
      if (r < 1e-3 || r >= best[i]) continue;
      const glm::dvec2 px = core::equirectPixel(d, bw, bh);
      const int u = std::clamp(static_cast<int>(px.x), 0, bw - 1), v = std::clamp(static_cast<int>(px.y), 0, bh - 1);
      if (r > range[static_cast<std::size_t>(v) * bw + u] + o.occlusionTolerance + o.occlusionRelative * r) continue;
      const glm::dvec2 full = core::equirectPixel(d, image->width, image->height);
      const int x = std::clamp(static_cast<int>(full.x), 0, image->width - 1);
      const int y = std::clamp(static_cast<int>(full.y), 0, image->height - 1);
      colours[i] = {image->at(x, y, 0), image->at(x, y, 1), image->at(x, y, 2)};
      best[i] = static_cast<float>(r);
    }
    progress.set(vi + 1);
  }
  progress.end();
  for (float b : best) (std::isfinite(b) ? sources.fromPanorama : sources.fromRgbd) += 1;
  cloud.colors = std::move(colours);
  return sources;
}

std::vector<PanoramaView> panoramaViews(const RgbdRecording& recording,
                                       const std::vector<std::pair<double, core::Pose>>& cameraTrajectory,
                                       std::size_t* outside) {
  const core::Pose cameraToPanorama = recording.cameraMount.inverse() * recording.panoramaMount;
  const auto& traj = cameraTrajectory;
  // Where the frames carry the robot's own estimate (odometry.txt), the superimposition's correction
  // of it, worldFromBase(superimposed) * worldFromBase(own)^-1, changes slowly while the robot itself
  // may be turning fast between two frames; so the correction is interpolated and applied to the
  // panorama's own base estimate at its exact time.
  // Each frame's own base estimate with the inverse of its camera mount (at its tilt reading).
  std::map<double, std::pair<core::Pose, core::Pose>> ownBase;
  for (const RecordingFrame& f : recording.frames)
    if (f.odometryBase) ownBase.emplace(f.timestamp, std::pair{*f.odometryBase, recording.mountAt(f).inverse()});
  auto correction = [&](const std::pair<double, core::Pose>& entry) -> std::optional<core::Pose> {
    auto it = ownBase.find(entry.first);
    if (it == ownBase.end()) return std::nullopt;
    return entry.second * it->second.second * it->second.first.inverse();
  };
  std::vector<PanoramaView> views;
  std::size_t missed = 0;
  for (const RecordingPanorama& pano : recording.panoramas) {
    auto it = std::lower_bound(traj.begin(), traj.end(), pano.timestamp,
                               [](const auto& a, double t) { return a.first < t; });
    // The trajectory entry (or pair) around the panorama: exact, bracketing within 1 s, or the
    // nearest within 0.2 s at either end.
    const std::pair<double, core::Pose>* a = nullptr;
    const std::pair<double, core::Pose>* b = nullptr;
    if (it != traj.end() && it->first == pano.timestamp) {
      a = b = &*it;  // lower_bound lands on an exact match whatever came before
    } else if (it != traj.end() && it != traj.begin() && it->first - (it - 1)->first < 1.0) {
      a = &*(it - 1);
      b = &*it;
    } else if (it != traj.end() && std::abs(it->first - pano.timestamp) < (correction(*it) ? 1.0 : 0.2)) {
      a = b = &*it;  // with the robot's own estimate the nearest correction carries 1 s either way
    } else if (it != traj.begin() && std::abs((it - 1)->first - pano.timestamp) < (correction(*(it - 1)) ? 1.0 : 0.2)) {
      a = b = &*(it - 1);
    }
    if (!a) {
      ++missed;
      continue;
    }
    const double s = (b->first > a->first) ? (pano.timestamp - a->first) / (b->first - a->first) : 0.0;
    const auto ca = correction(*a), cb = correction(*b);
    core::Pose worldFromPanorama;
    if (ca && cb)
      worldFromPanorama = core::Pose::interpolate(*ca, *cb, s) * pano.estimatedBase * recording.panoramaMount;
    else  // no own estimate (and so no tilt reading): the camera trajectory through the fixed mounts
      worldFromPanorama = core::Pose::interpolate(a->second, b->second, s) * cameraToPanorama;
    views.push_back({pano.timestamp, pano.image, worldFromPanorama});
  }
  if (outside) *outside = missed;
  return views;
}

}  // namespace bsvr::mapping
