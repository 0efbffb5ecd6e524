#include "KinectNoise.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace bsvr::sim {

void applyKinectDepthModel(core::ImageF& depth, const DepthNoise& m, bool random, std::mt19937_64& rng) {
  const int w = depth.width, h = depth.height;
  const core::ImageF truth = depth;
  std::normal_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Disparity d = f b s / z in 1/s pixel units; the Kinect reports integer d.
  const double fbs = m.disparityFocal * m.disparityBaseline * m.disparitySubpixels;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double z = truth.at(x, y);
      float& out = depth.at(x, y);
      if (z <= 0.0) {
        out = 0.0f;
        continue;
      }
      // The structured-light pattern cannot be matched across a depth edge; pixels at the image
      // border count their missing neighbours as an edge too.
      double lo = z, hi = z;
      bool border = false;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          const double n = truth.at(xx, yy);
          if (n <= 0.0) border = true;
          lo = std::min(lo, n);
          hi = std::max(hi, n);
        }
      if (border || hi - lo > m.edgeThreshold * z) {
        out = 0.0f;
        continue;
      }
      double meas = z;
      if (random) {
        meas += m.sigmaCoefficient * z * z * unit(rng);
        if (m.disparityQuantisation && fbs > 0.0) {
          const double d = std::round(fbs / std::max(meas, 1e-6));
          meas = d > 0.0 ? fbs / d : 0.0;
        } else if (m.quantisationStepM > 0.0) {
          meas = std::round(meas / m.quantisationStepM) * m.quantisationStepM;
        }
        if (uniform(rng) < m.dropoutRate) meas = 0.0;
      }
      if (meas < m.minDepth || meas > m.maxDepth) meas = 0.0;
      out = static_cast<float>(meas);
    }
  }
}

void addColourNoise(core::ImageU8& rgb, double sigma, std::mt19937_64& rng) {
  if (!(sigma > 0.0)) return;
  // Image noise lands on integers anyway, so draw round(N(0, sigma)) directly from a table of its
  // exact discrete distribution (4096 equally likely entries filled by the cumulative probabilities
  // P(round(sigma Z) <= k) = Phi((k + 0.5) / sigma)); five 12-bit draws per 64-bit random number make
  // this ~20x cheaper than a normal_distribution per channel value.
  constexpr int kBits = 12, kSize = 1 << kBits;
  std::vector<int> table(kSize);
  const int kMax = static_cast<int>(std::ceil(6.0 * sigma)) + 1;
  int k = -kMax;
  for (int i = 0; i < kSize; ++i) {
    const double q = (i + 0.5) / kSize;
    while (k < kMax && 0.5 * std::erfc(-(k + 0.5) / (sigma * std::numbers::sqrt2)) < q) ++k;
    table[i] = k;
  }
  std::uint64_t bits = 0;
  int left = 0;
  for (auto& v : rgb.data) {
    if (left == 0) {
      bits = rng();
      left = 64 / kBits;
    }
    const int noise = table[bits & (kSize - 1)];
    bits >>= kBits;
    --left;
    v = static_cast<std::uint8_t>(std::clamp(static_cast<int>(v) + noise, 0, 255));
  }
}

}  // namespace bsvr::sim
