#include "bsvr/mapping/rgbd/DepthFrame.h"

#include <glm/geometric.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <tuple>

namespace bsvr::mapping {
namespace {

// Undistorted normalised ray (x/z, y/z) per pixel. Undistortion is iterative and costs far more than a
// frame's worth of arithmetic, so it is done once per camera and shared by every frame (and thread).
using RayTable = std::vector<glm::vec2>;

std::shared_ptr<const RayTable> buildRays(const core::CameraIntrinsics& k) {
  auto rays = std::make_shared<RayTable>(static_cast<std::size_t>(k.width) * k.height);
  if (k.distortion.isZero()) {
    for (int y = 0; y < k.height; ++y)
      for (int x = 0; x < k.width; ++x)
        (*rays)[static_cast<std::size_t>(y) * k.width + x] =
            glm::vec2(static_cast<float>((x - k.cx) / k.fx), static_cast<float>((y - k.cy) / k.fy));
    return rays;
  }
  std::vector<cv::Point2d> pixels;
  pixels.reserve(rays->size());
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) pixels.emplace_back(x, y);
  const cv::Matx33d camera(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const auto d = k.distortion.toOpenCvOrder();
  const cv::Mat dist(1, 8, CV_64F, const_cast<double*>(d.data()));
  std::vector<cv::Point2d> normalised;
  cv::undistortPoints(pixels, normalised, camera, dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-12));
  // OpenCV's fixed-point iteration can stall near the corners of strongly distorted lenses (TUM fr1's
  // k3 = 1.16); where re-distorting misses the pixel, core's Gauss-Newton inverse takes over.
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    glm::dvec2 n(normalised[i].x, normalised[i].y);
    const glm::dvec2 back = k.distortNormalized(n);
    const double err = std::hypot((back.x * k.fx + k.cx) - pixels[i].x, (back.y * k.fy + k.cy) - pixels[i].y);
    if (!(err < 1e-3)) n = k.undistortNormalized({(pixels[i].x - k.cx) / k.fx, (pixels[i].y - k.cy) / k.fy});
    (*rays)[i] = glm::vec2(static_cast<float>(n.x), static_cast<float>(n.y));
  }
  return rays;
}

std::shared_ptr<const RayTable> raysFor(const core::CameraIntrinsics& k) {
  using Key = std::tuple<int, int, double, double, double, double, std::array<double, 8>>;
  static std::mutex mutex;
  static std::vector<std::pair<Key, std::shared_ptr<const RayTable>>> cache;
  const Key key{k.width, k.height, k.fx, k.fy, k.cx, k.cy, k.distortion.toOpenCvOrder()};
  std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [kk, table] : cache)
    if (kk == key) return table;
  auto table = buildRays(k);
  // A run uses one or two cameras; a small bound keeps tests with many synthetic cameras from growing it.
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.emplace_back(key, table);
  return table;
}

}  // namespace

DepthFrame prepareDepthFrame(const core::ImageF& depthMetres, const core::CameraIntrinsics& intrinsics,
                             const DepthFrameOptions& options) {
  DepthFrame f;
  prepareDepthFrame(depthMetres, intrinsics, options, f);
  return f;
}

void prepareDepthFrame(const core::ImageF& depthMetres, const core::CameraIntrinsics& intrinsics,
                       const DepthFrameOptions& options, DepthFrame& f) {
  BSVR_ASSERT(depthMetres.channels == 1, "prepareDepthFrame(): depth must have one channel");
  BSVR_ASSERT(depthMetres.width == intrinsics.width && depthMetres.height == intrinsics.height,
              "prepareDepthFrame(): depth image and intrinsics differ in size");
  const int w = depthMetres.width, h = depthMetres.height;
  const std::size_t n = depthMetres.pixelCount();
  const auto rays = raysFor(intrinsics);
  const glm::vec3 nan(std::numeric_limits<float>::quiet_NaN());

  f.width = w;
  f.height = h;
  f.points.resize(n);
  f.normals.resize(n);
  f.usable.resize(n);

  // z: valid depth or 0; 0 makes "a neighbour without depth" a boundary through the min filter below.
  // Scratch images reused per thread: fresh allocations of this size cost page faults every frame.
  // (References: the row loop below runs on pool threads, where the names would mean their own copies.)
  thread_local cv::Mat zBuf, zMinBuf, zMaxBuf;
  cv::Mat &z = zBuf, &zMin = zMinBuf, &zMax = zMaxBuf;
  z.create(h, w, CV_32F);
  const float minD = static_cast<float>(options.minDepth), maxD = static_cast<float>(options.maxDepth);
  float* zw = z.ptr<float>();
  for (std::size_t i = 0; i < n; ++i) {
    const float d = depthMetres.data[i];
    const bool ok = d >= minD && d <= maxD;  // false for NaN
    zw[i] = ok ? d : 0.0f;
    const glm::vec2 r = (*rays)[i];
    f.points[i] = ok ? glm::vec3(r.x * d, r.y * d, d) : nan;
  }

  // A pixel is a boundary when the window's min or max depth is off by more than the relative jump:
  // separable min/max filters make this O(1) per pixel whatever the radius.
  const int br = std::max(0, options.boundaryRadius);
  if (br > 0) {
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * br + 1, 2 * br + 1));
    cv::erode(z, zMin, kernel);   // border: +max, so the image edge is not a boundary
    cv::dilate(z, zMax, kernel);  // border: -max
  } else {
    z.copyTo(zMin);
    z.copyTo(zMax);
  }
  const float jump = static_cast<float>(options.boundaryJump);
  const int r = std::max(1, options.normalRadius);
  // A normal's neighbour must be on the same surface: the boundary test's relative jump, scaled to the
  // neighbour's distance (a pixel more than boundaryRadius from a step is not a boundary but would
  // still reach across it).
  const float neighbourJump = jump * static_cast<float>(r) / static_cast<float>(std::max(1, br));
  const float* zp = z.ptr<float>();
  // Rows in parallel stripes (the pool's threads; serial when called from inside another parallel
  // region): at VGA this loop is most of the frame's cost.
  const int stripes = options.parallel ? std::max(1, std::min(cv::getNumThreads(), h / 16)) : 1;
  std::vector<std::size_t> counts(static_cast<std::size_t>(stripes), 0);
  const auto rows = [&](const cv::Range& range) {
    for (int sIdx = range.start; sIdx < range.end; ++sIdx) {
      std::size_t usable = 0;
      const int yBegin = h * sIdx / stripes, yEnd = h * (sIdx + 1) / stripes;
      for (int y = yBegin; y < yEnd; ++y) {
        const float* zmin = zMin.ptr<float>(y);
        const float* zmax = zMax.ptr<float>(y);
        const int y0 = std::max(0, y - r), y1 = std::min(h - 1, y + r);
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          f.normals[i] = nan;
          f.usable[i] = 0;
          const float d = zp[i];
          if (d == 0.0f) continue;
          const float tol = jump * d;
          if (zmax[x] - d > tol || d - zmin[x] > tol) continue;
          const float ntol = neighbourJump * d;
          const auto same = [&](std::size_t j) { return zp[j] != 0.0f && std::abs(zp[j] - d) <= ntol; };
          const int x0 = std::max(0, x - r), x1 = std::min(w - 1, x + r);
          const std::size_t il = static_cast<std::size_t>(y) * w + x0, ir = static_cast<std::size_t>(y) * w + x1;
          const std::size_t iu = static_cast<std::size_t>(y0) * w + x, id = static_cast<std::size_t>(y1) * w + x;
          // Central difference where both neighbours are on the surface, one-sided otherwise.
          const bool l = il != i && same(il), rr = ir != i && same(ir);
          const bool u = iu != i && same(iu), dn = id != i && same(id);
          if (!(l || rr) || !(u || dn)) continue;
          const glm::vec3& p = f.points[i];
          const glm::vec3 tx = (rr ? f.points[ir] : p) - (l ? f.points[il] : p);
          const glm::vec3 ty = (dn ? f.points[id] : p) - (u ? f.points[iu] : p);
          glm::vec3 nrm = glm::cross(ty, tx);  // x right, y down: ty x tx points towards the camera
          const float len2 = glm::dot(nrm, nrm);
          if (!(len2 > 0.0f)) continue;
          nrm *= 1.0f / std::sqrt(len2);
          if (glm::dot(nrm, p) > 0.0f) nrm = -nrm;
          f.normals[i] = nrm;
          f.usable[i] = 1;
          ++usable;
        }
      }
      counts[static_cast<std::size_t>(sIdx)] = usable;
    }
  };
  if (stripes > 1)
    cv::parallel_for_(cv::Range(0, stripes), rows);
  else
    rows(cv::Range(0, 1));
  std::size_t usable = 0;
  for (std::size_t c : counts) usable += c;
  f.usableCount = usable;
}

}  // namespace bsvr::mapping
