// mapping/rgbd: image feature points with depth (the paper's F_s). SURF is not in Debian's OpenCV,
// so ORB is used (oriented FAST + rotated BRIEF, 256-bit descriptors): fast enough for 30 frames/s
// on two cores and rotation invariant for the hand-held mode. Each keypoint keeps the 3D point of
// its pixel when that pixel is usable in the DepthFrame; keypoints without depth are dropped.
#pragma once
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "bsvr/core/Image.h"
#include "bsvr/mapping/rgbd/DepthFrame.h"

namespace bsvr::mapping {

struct FeatureOptions {
  int maxFeatures = 1000;
  float scaleFactor = 1.2f;
  int levels = 8;
  int fastThreshold = 20;
  // Matching: Hamming distance limit and Lowe's ratio test against the second best; cross-check.
  int maxHamming = 64;
  float ratio = 0.8f;
};

struct Feature {
  glm::vec2 pixel{0.0f};
  glm::vec3 point{0.0f};  // camera frame, metres
  std::array<std::uint8_t, 32> descriptor{};
};

std::vector<Feature> extractFeatures(const core::ImageU8& rgb, const DepthFrame& depth,
                                     const FeatureOptions& options = {});

// Index pairs (into a, into b) of mutual best matches passing the ratio test.
std::vector<std::pair<int, int>> matchFeatures(const std::vector<Feature>& a, const std::vector<Feature>& b,
                                               const FeatureOptions& options = {});

}  // namespace bsvr::mapping
