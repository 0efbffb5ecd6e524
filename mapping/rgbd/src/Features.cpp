#include "bsvr/mapping/rgbd/Features.h"

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>

namespace bsvr::mapping {
namespace {

cv::Mat descriptorMat(const std::vector<Feature>& f) {
  cv::Mat m(static_cast<int>(f.size()), 32, CV_8U);
  for (std::size_t i = 0; i < f.size(); ++i) std::memcpy(m.ptr(static_cast<int>(i)), f[i].descriptor.data(), 32);
  return m;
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
  const cv::Mat da = descriptorMat(a), db = descriptorMat(b);
  cv::BFMatcher matcher(cv::NORM_HAMMING, false);
  std::vector<std::vector<cv::DMatch>> ab, ba;
  matcher.knnMatch(da, db, ab, 2);
  matcher.knnMatch(db, da, ba, 1);
  for (const auto& m : ab) {
    if (m.empty()) continue;
    const cv::DMatch& best = m[0];
    if (best.distance > static_cast<float>(options.maxHamming)) continue;
    // Ratio test only where a second candidate exists (b may hold a single feature).
    if (m.size() > 1 && !(best.distance < options.ratio * m[1].distance)) continue;
    const auto& back = ba[best.trainIdx];
    if (back.empty() || back[0].trainIdx != best.queryIdx) continue;
    out.emplace_back(best.queryIdx, best.trainIdx);
  }
  return out;
}

}  // namespace bsvr::mapping
