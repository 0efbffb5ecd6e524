// engine/core: plain CPU images, row-major, top row first, interleaved channels.
// ImageU8 holds RGB8 (3 channels), RGBA8 (4) or grey (1); depth is either raw uint16 with a scale
// (units per metre, 5000 for TUM/Kinect PNGs) or float metres (0 = no measurement).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "bsvr/core/Assert.h"

namespace bsvr::core {

template <class T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c, T fill = T{})
      : width(w), height(h), channels(c), data(static_cast<std::size_t>(w) * h * c, fill) {
    BSVR_ASSERT(w >= 0 && h >= 0 && c > 0, "Image(): negative size or no channels");
  }

  bool empty() const { return data.empty(); }
  std::size_t pixelCount() const { return static_cast<std::size_t>(width) * height; }
  std::size_t index(int x, int y, int c = 0) const {
    return (static_cast<std::size_t>(y) * width + x) * channels + c;
  }
  T& at(int x, int y, int c = 0) { return data[index(x, y, c)]; }
  const T& at(int x, int y, int c = 0) const { return data[index(x, y, c)]; }
  bool operator==(const Image&) const = default;
};

using ImageU8 = Image<std::uint8_t>;
using ImageU16 = Image<std::uint16_t>;
using ImageF = Image<float>;

struct DepthImage16 {
  ImageU16 raw;                  // 0 = no measurement
  double unitsPerMetre = 5000.0;  // TUM / Kinect PNG convention

  // Float metres; raw 0 becomes 0 (no measurement).
  ImageF toMetres() const;
  // Quantises metres; non-finite, negative or out-of-range values become 0 (no measurement).
  static DepthImage16 fromMetres(const ImageF& metres, double unitsPerMetre = 5000.0);
};

// Mean absolute difference per channel value and the share of values that differ by more than
// `threshold`; used by golden-image tests.
struct ImageDiff {
  double meanAbs = 0.0;
  double shareAbove = 0.0;
  int maxAbs = 0;
};
ImageDiff compareImages(const ImageU8& a, const ImageU8& b, int threshold);

}  // namespace bsvr::core
