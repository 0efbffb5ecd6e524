#include "bsvr/mapping/rgbd/Features.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <limits>

namespace bsvr::mapping {
namespace {

// Brute-force Hamming matching (what cv::BFMatcher's knnMatch does, same tie rules: the lowest
// index wins among equal distances), but with the distances of every pair computed once for both
// directions of the cross-check and without OpenCV's per-pair dispatch: at 1000 x 1000 features
// against a window of keyframes, BFMatcher was a fifth of the mapper's time.
struct Descriptor64 {
  std::uint64_t w[4];
};
struct RowBest {
  int best = std::numeric_limits<int>::max(), second = std::numeric_limits<int>::max(), bestIdx = -1;
};

// popcnt where the CPU has it (runtime dispatch; the build targets baseline x86-64).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("popcnt", "default")))
#endif
void hammingBest(const Descriptor64* a, int na, const Descriptor64* b, int nb, RowBest* rows, int* colBest,
                 int* colIdx) {
  for (int i = 0; i < na; ++i) {
    const Descriptor64 q = a[i];
    RowBest r;
    for (int j = 0; j < nb; ++j) {
      const int d = __builtin_popcountll(q.w[0] ^ b[j].w[0]) + __builtin_popcountll(q.w[1] ^ b[j].w[1]) +
                    __builtin_popcountll(q.w[2] ^ b[j].w[2]) + __builtin_popcountll(q.w[3] ^ b[j].w[3]);
      if (d < r.second) {
        if (d < r.best) {
          r.second = r.best;
          r.best = d;
          r.bestIdx = j;
        } else {
          r.second = d;
        }
      }
      if (d < colBest[j]) {
        colBest[j] = d;
        colIdx[j] = i;
      }
    }
    rows[i] = r;
  }
}

}  // namespace

std::vector<Feature> extractFeatures(const core::ImageU8& rgb, const DepthFrame& depth, const FeatureOptions& options) {
  BSVR_ASSERT(rgb.channels == 1 || rgb.channels == 3 || rgb.channels == 4, "extractFeatures(): 1, 3 or 4 channels");
  BSVR_ASSERT(rgb.width == depth.width && rgb.height == depth.height,
              "extractFeatures(): colour and depth frames differ in size");
  std::vector<Feature> out;
  if (rgb.empty()) return out;
  cv::Mat grey;
  const cv::Mat src(rgb.height, rgb.width, CV_8UC(rgb.channels), const_cast<std::uint8_t*>(rgb.data.data()));
  if (rgb.channels == 1)
    grey = src;
  else
    cv::cvtColor(src, grey, rgb.channels == 3 ? cv::COLOR_RGB2GRAY : cv::COLOR_RGBA2GRAY);

  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  try {
    cv::Ptr<cv::ORB> orb = cv::ORB::create(options.maxFeatures, options.scaleFactor, options.levels, 31, 0, 2,
                                           cv::ORB::HARRIS_SCORE, 31, options.fastThreshold);
    orb->detectAndCompute(grey, cv::noArray(), keypoints, descriptors);
  } catch (const cv::Exception&) {
    return out;  // only on invalid options (e.g. scaleFactor <= 1): no features rather than a crash
  }
  out.reserve(keypoints.size());
  for (std::size_t i = 0; i < keypoints.size(); ++i) {
    const int x = static_cast<int>(std::lround(keypoints[i].pt.x));
    const int y = static_cast<int>(std::lround(keypoints[i].pt.y));
    if (x < 0 || y < 0 || x >= depth.width || y >= depth.height) continue;
    const std::size_t idx = depth.index(x, y);
    if (!depth.usable[idx]) continue;
    Feature f;
    f.pixel = glm::vec2(keypoints[i].pt.x, keypoints[i].pt.y);
    f.point = depth.points[idx];
    std::memcpy(f.descriptor.data(), descriptors.ptr(static_cast<int>(i)), 32);
    out.push_back(f);
  }
  return out;
}

std::vector<std::pair<int, int>> matchFeatures(const std::vector<Feature>& a, const std::vector<Feature>& b,
                                               const FeatureOptions& options) {
  std::vector<std::pair<int, int>> out;
  if (a.empty() || b.empty()) return out;
  const auto na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
  std::vector<Descriptor64> da(a.size()), db(b.size());
  for (std::size_t i = 0; i < a.size(); ++i) std::memcpy(da[i].w, a[i].descriptor.data(), 32);
  for (std::size_t j = 0; j < b.size(); ++j) std::memcpy(db[j].w, b[j].descriptor.data(), 32);
  std::vector<RowBest> rows(a.size());
  std::vector<int> colBest(b.size(), std::numeric_limits<int>::max()), colIdx(b.size(), -1);
  hammingBest(da.data(), na, db.data(), nb, rows.data(), colBest.data(), colIdx.data());
  for (int i = 0; i < na; ++i) {
    const RowBest& m = rows[static_cast<std::size_t>(i)];
    if (m.best > options.maxHamming) continue;
    // Ratio test only where a second candidate exists (b may hold a single feature).
    if (nb > 1 && !(static_cast<float>(m.best) < options.ratio * static_cast<float>(m.second))) continue;
    if (colIdx[static_cast<std::size_t>(m.bestIdx)] != i) continue;
    out.emplace_back(i, m.bestIdx);
  }
  return out;
}

}  // namespace bsvr::mapping
