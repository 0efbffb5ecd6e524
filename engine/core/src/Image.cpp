#include "bsvr/core/Image.h"

#include <cmath>
#include <cstdlib>
#include <limits>

namespace bsvr::core {

ImageF DepthImage16::toMetres() const {
  ImageF out(raw.width, raw.height, 1, 0.0f);
  const double s = 1.0 / unitsPerMetre;
  for (std::size_t i = 0; i < raw.data.size(); ++i) out.data[i] = static_cast<float>(raw.data[i] * s);
  return out;
}

DepthImage16 DepthImage16::fromMetres(const ImageF& metres, double unitsPerMetre) {
  BSVR_ASSERT(metres.channels == 1, "DepthImage16::fromMetres(): depth must have one channel");
  DepthImage16 out;
  out.unitsPerMetre = unitsPerMetre;
  out.raw = ImageU16(metres.width, metres.height, 1, 0);
  const double maxValue = std::numeric_limits<std::uint16_t>::max();
  for (std::size_t i = 0; i < metres.data.size(); ++i) {
    const double v = std::round(static_cast<double>(metres.data[i]) * unitsPerMetre);
    out.raw.data[i] = (std::isfinite(v) && v > 0.0 && v <= maxValue) ? static_cast<std::uint16_t>(v) : 0;
  }
  return out;
}

ImageDiff compareImages(const ImageU8& a, const ImageU8& b, int threshold) {
  BSVR_ASSERT(a.width == b.width && a.height == b.height && a.channels == b.channels,
              "compareImages(): images differ in size");
  ImageDiff d;
  if (a.data.empty()) return d;
  std::size_t above = 0;
  double sum = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    const int diff = std::abs(static_cast<int>(a.data[i]) - static_cast<int>(b.data[i]));
    sum += diff;
    if (diff > threshold) ++above;
    if (diff > d.maxAbs) d.maxAbs = diff;
  }
  d.meanAbs = sum / static_cast<double>(a.data.size());
  d.shareAbove = static_cast<double>(above) / static_cast<double>(a.data.size());
  return d;
}

}  // namespace bsvr::core
