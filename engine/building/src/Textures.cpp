#include "Textures.h"

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "Random.h"

namespace bsvr::building {
namespace {

core::ImageU8 toCore(const cv::Mat& m) {
  CV_Assert(m.type() == CV_8UC3 || m.type() == CV_8UC1);
  core::ImageU8 img(m.cols, m.rows, m.channels());
  for (int y = 0; y < m.rows; ++y) std::memcpy(&img.at(0, y), m.ptr(y), static_cast<std::size_t>(m.cols) * m.channels());
  return img;
}

// Smooth noise in [0, 1] that wraps around both edges: a coarse random grid is tiled 3x3, upsampled
// and the middle cut out, so the seams match.
cv::Mat tileableNoise(int w, int h, int cellsX, int cellsY, Random& rng) {
  cv::Mat coarse(cellsY, cellsX, CV_32F);
  for (int y = 0; y < cellsY; ++y)
    for (int x = 0; x < cellsX; ++x) coarse.at<float>(y, x) = static_cast<float>(rng.uniform());
  cv::Mat tiled, big;
  cv::repeat(coarse, 3, 3, tiled);
  cv::resize(tiled, big, cv::Size(3 * w, 3 * h), 0, 0, cv::INTER_CUBIC);
  return big(cv::Rect(w, h, w, h)).clone();
}

// Adds smooth and per-texel noise, both of amplitude `amp` (grey levels).
void addNoise(cv::Mat& img, Random& rng, double smoothAmp, double fineAmp, int cellsX, int cellsY) {
  const cv::Mat smooth = tileableNoise(img.cols, img.rows, cellsX, cellsY, rng);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double d = (smooth.at<float>(y, x) - 0.5) * 2.0 * smoothAmp + (rng.uniform() - 0.5) * 2.0 * fineAmp;
      cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
      for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>(p[c] + d);
    }
}

cv::Scalar jitter(const cv::Scalar& base, double amount, Random& rng) {
  const double d = rng.uniform(-amount, amount);
  return {std::clamp(base[0] + d, 0.0, 255.0), std::clamp(base[1] + d, 0.0, 255.0), std::clamp(base[2] + d, 0.0, 255.0)};
}

cv::Scalar randomColour(Random& rng) {
  // Saturated, varied colours (posters), in RGB order like every Mat here.
  static const std::array<cv::Scalar, 12> palette{{{220, 40, 40}, {240, 140, 20}, {245, 210, 30}, {60, 170, 70},
                                                   {30, 120, 200}, {120, 60, 170}, {20, 20, 30}, {250, 250, 245},
                                                   {200, 80, 140}, {40, 180, 180}, {130, 90, 50}, {90, 90, 100}}};
  return jitter(palette[rng.integer(0, static_cast<int>(palette.size()) - 1)], 20, rng);
}

std::string randomWord(Random& rng, int minLen, int maxLen, bool upper) {
  std::string s;
  const int n = rng.integer(minLen, maxLen);
  for (int i = 0; i < n; ++i) s += static_cast<char>((upper ? 'A' : 'a') + rng.integer(0, 25));
  return s;
}

void drawTextLines(cv::Mat& img, cv::Rect area, Random& rng, double scale, const cv::Scalar& colour) {
  const int lineH = std::max(6, static_cast<int>(std::lround(22 * scale)));
  for (int y = area.y + lineH; y < area.y + area.height; y += lineH + lineH / 3) {
    int x = area.x;
    while (true) {
      const std::string w = randomWord(rng, 2, 8, false);
      int base = 0;
      const cv::Size sz = cv::getTextSize(w, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
      if (x + sz.width > area.x + area.width) break;
      cv::putText(img, w, {x, y}, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
      x += sz.width + std::max(4, sz.height / 2);
    }
  }
}

void drawPoster(cv::Mat& img, Random& rng) {
  const int w = img.cols, h = img.rows;
  img.setTo(jitter({235, 230, 220}, 20, rng));
  // Random shapes make corners and blobs for ORB/SIFT; overlapping them keeps every poster unique.
  const int shapes = rng.integer(10, 18);
  for (int i = 0; i < shapes; ++i) {
    const cv::Scalar c = randomColour(rng);
    const cv::Point p(rng.integer(0, w - 1), rng.integer(h / 5, h - 1));
    const int r = rng.integer(std::max(3, w / 25), std::max(4, w / 6));
    switch (rng.integer(0, 3)) {
      case 0: cv::circle(img, p, r, c, cv::FILLED, cv::LINE_AA); break;
      case 1: cv::rectangle(img, p, p + cv::Point(r, rng.integer(r / 2, 2 * r)), c, cv::FILLED); break;
      case 2: {
        std::vector<cv::Point> tri{p, p + cv::Point(rng.integer(-r, r), r), p + cv::Point(r, rng.integer(-r, r))};
        cv::fillConvexPoly(img, tri, c, cv::LINE_AA);
        break;
      }
      default: cv::line(img, p, p + cv::Point(rng.integer(-2 * r, 2 * r), rng.integer(-2 * r, 2 * r)), c,
                        std::max(2, r / 4), cv::LINE_AA);
    }
  }
  // Title bar with a headline.
  const cv::Scalar bar = randomColour(rng);
  cv::rectangle(img, {0, 0}, {w - 1, h / 5}, bar, cv::FILLED);
  const double scale = std::max(0.3, h / 5.0 / 40.0);
  const cv::Scalar ink = (bar[0] + bar[1] + bar[2]) / 3 > 128 ? cv::Scalar(15, 15, 20) : cv::Scalar(250, 250, 250);
  cv::putText(img, randomWord(rng, 4, 9, true), {w / 20, h / 5 - h / 20}, cv::FONT_HERSHEY_DUPLEX, scale, ink, 1,
              cv::LINE_AA);
  drawTextLines(img, {w / 20, h - h / 6, w - w / 10, h / 6 - 2}, rng, scale * 0.35, {30, 30, 30});
}

void drawPicture(cv::Mat& img, Random& rng) {
  const int w = img.cols, h = img.rows;
  // A landscape: sky gradient, sun, layered mountain ridges, a lake.
  const cv::Scalar skyTop = jitter({70, 120, 200}, 30, rng), skyBottom = jitter({200, 220, 240}, 20, rng);
  for (int y = 0; y < h; ++y) {
    const double t = static_cast<double>(y) / h;
    cv::line(img, {0, y}, {w - 1, y}, skyTop * (1 - t) + skyBottom * t);
  }
  cv::circle(img, {rng.integer(w / 8, 7 * w / 8), rng.integer(h / 10, h / 3)}, rng.integer(h / 14, h / 7),
             jitter({250, 220, 120}, 20, rng), cv::FILLED, cv::LINE_AA);
  const int layers = rng.integer(3, 5);
  for (int l = 0; l < layers; ++l) {
    std::vector<cv::Point> ridge{{0, h - 1}};
    const int baseY = h / 3 + l * h / (2 * layers);
    for (int x = 0; x <= w; x += std::max(4, w / rng.integer(6, 14)))
      ridge.emplace_back(x, std::clamp(baseY + rng.integer(-h / 6, h / 6), 0, h - 1));
    ridge.emplace_back(w - 1, h - 1);
    const double shade = 0.4 + 0.6 * (layers - l) / layers;
    cv::fillPoly(img, std::vector<std::vector<cv::Point>>{ridge},
                 jitter(cv::Scalar(60, 110, 70) * shade + cv::Scalar(40, 40, 50) * (1 - shade), 25, rng), cv::LINE_AA);
  }
  // Trees: small dark triangles along the bottom.
  for (int i = rng.integer(4, 10); i > 0; --i) {
    const int x = rng.integer(0, w - 1), y = rng.integer(3 * h / 4, h - 1), s = rng.integer(h / 20, h / 8);
    std::vector<cv::Point> tri{{x, y - 2 * s}, {x - s / 2, y}, {x + s / 2, y}};
    cv::fillConvexPoly(img, tri, jitter({25, 70, 35}, 15, rng), cv::LINE_AA);
  }
}

void drawCheckerboard(cv::Mat& img, Random& rng) {
  const int w = img.cols, h = img.rows;
  img.setTo(cv::Scalar(245, 245, 245));
  const int cols = rng.integer(5, 9), rows = std::max(3, cols * h / w);
  const int margin = std::max(2, std::min(w, h) / 12);
  const double cw = static_cast<double>(w - 2 * margin) / cols, ch = static_cast<double>(h - 2 * margin) / rows;
  const cv::Scalar dark = rng.chance(0.5) ? cv::Scalar(15, 15, 15) : randomColour(rng);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if ((r + c) % 2 == 0)
        cv::rectangle(img, cv::Point(static_cast<int>(margin + c * cw), static_cast<int>(margin + r * ch)),
                      cv::Point(static_cast<int>(margin + (c + 1) * cw) - 1, static_cast<int>(margin + (r + 1) * ch) - 1),
                      dark, cv::FILLED);
  // A few coloured dots break the symmetry so the board's orientation is unique.
  for (int i = 0; i < 3; ++i)
    cv::circle(img, {rng.integer(margin, w - margin), rng.integer(margin, h - margin)}, std::max(2, margin / 2),
               randomColour(rng), cv::FILLED, cv::LINE_AA);
}

void drawTextNotice(cv::Mat& img, Random& rng) {
  const int w = img.cols, h = img.rows;
  img.setTo(jitter({248, 246, 240}, 6, rng));
  const cv::Scalar head = randomColour(rng);
  cv::rectangle(img, {0, 0}, {w - 1, h / 8}, head, cv::FILLED);
  const double scale = std::max(0.25, h / 420.0);
  cv::putText(img, randomWord(rng, 5, 10, true), {w / 16, h / 8 - h / 40}, cv::FONT_HERSHEY_DUPLEX, scale * 1.6,
              {250, 250, 250}, 1, cv::LINE_AA);
  drawTextLines(img, {w / 16, h / 8 + 4, w - w / 8, h - h / 8 - h / 10}, rng, scale, {25, 25, 40});
  // An exit-plan-like pictogram in a corner.
  const cv::Point c(w - w / 6, h - h / 8);
  cv::rectangle(img, c - cv::Point(w / 10, h / 14), c + cv::Point(w / 10, h / 14), {30, 150, 60}, cv::FILLED);
  cv::arrowedLine(img, c - cv::Point(w / 14, 0), c + cv::Point(w / 14, 0), {255, 255, 255}, 2, cv::LINE_AA, 0, 0.4);
}

}  // namespace

core::ImageU8 floorTexture(const std::string& style, std::uint64_t seed, int widthPx, double tilePx) {
  Random rng(seed);
  cv::Mat img(widthPx, widthPx, CV_8UC3);
  if (style == "wood") {
    img.setTo(cv::Scalar(150, 105, 65));
    const int plank = std::max(4, static_cast<int>(std::lround(tilePx * 0.3)));
    for (int y0 = 0; y0 < widthPx; y0 += plank) {
      const int y1 = std::min(widthPx, y0 + plank) - 1;
      int x = rng.integer(0, widthPx - 1);
      const int start = x;
      while (x < start + widthPx) {
        const int len = rng.integer(static_cast<int>(tilePx * 1.2), static_cast<int>(tilePx * 3.0));
        const int end = std::min(x + len, start + widthPx);
        const cv::Scalar c = jitter({150, 105, 65}, 22, rng);
        for (int xx = x; xx < end; ++xx) {
          const int wx = xx % widthPx;
          cv::line(img, {wx, y0}, {wx, y1}, c);
        }
        // Grain: thin darker lines along the plank.
        for (int g = rng.integer(1, 3); g > 0; --g) {
          const int gy = rng.integer(y0 + 1, std::max(y0 + 1, y1 - 1));
          for (int xx = x; xx < end; ++xx)
            if (rng.chance(0.8)) img.at<cv::Vec3b>(gy, xx % widthPx) = cv::Vec3b(110, 75, 45);
        }
        cv::line(img, {x % widthPx, y0}, {x % widthPx, y1}, {80, 55, 35});
        x = end;
      }
      cv::line(img, {0, y1}, {widthPx - 1, y1}, {85, 60, 40});
    }
    addNoise(img, rng, 6, 4, 10, 10);
  } else {  // tiles: terrazzo-like speckled tiles with grout lines
    const int n = std::max(1, static_cast<int>(std::lround(widthPx / tilePx)));
    for (int ty = 0; ty < n; ++ty)
      for (int tx = 0; tx < n; ++tx) {
        const int x0 = tx * widthPx / n, x1 = (tx + 1) * widthPx / n, y0 = ty * widthPx / n, y1 = (ty + 1) * widthPx / n;
        cv::rectangle(img, cv::Point(x0, y0), cv::Point(x1 - 1, y1 - 1), jitter({196, 192, 184}, 12, rng), cv::FILLED);
        const int speckles = (x1 - x0) * (y1 - y0) / 40;
        for (int i = 0; i < speckles; ++i) {
          const cv::Point p(rng.integer(x0 + 2, x1 - 3), rng.integer(y0 + 2, y1 - 3));
          const double v = rng.uniform();
          const cv::Scalar c = v < 0.6 ? jitter({120, 115, 105}, 30, rng) : v < 0.85 ? jitter({235, 232, 225}, 10, rng)
                                                                                   : jitter({150, 90, 70}, 30, rng);
          cv::circle(img, p, rng.integer(0, 1), c, cv::FILLED);
        }
        cv::line(img, {x0, y0}, {x1 - 1, y0}, {125, 122, 115}, 1);
        cv::line(img, {x0, y0}, {x0, y1 - 1}, {125, 122, 115}, 1);
      }
    addNoise(img, rng, 4, 3, 8, 8);
  }
  return toCore(img);
}

core::ImageU8 ceilingTexture(std::uint64_t seed, int widthPx, double tilePx) {
  Random rng(seed);
  cv::Mat img(widthPx, widthPx, CV_8UC3, cv::Scalar(236, 236, 232));
  const int n = std::max(1, static_cast<int>(std::lround(widthPx / tilePx)));
  for (int ty = 0; ty < n; ++ty)
    for (int tx = 0; tx < n; ++tx) {
      const int x0 = tx * widthPx / n, x1 = (tx + 1) * widthPx / n, y0 = ty * widthPx / n, y1 = (ty + 1) * widthPx / n;
      cv::rectangle(img, cv::Point(x0, y0), cv::Point(x1 - 1, y1 - 1), jitter({236, 236, 232}, 5, rng), cv::FILLED);
      for (int i = (x1 - x0) * (y1 - y0) / 30; i > 0; --i)
        img.at<cv::Vec3b>(rng.integer(y0 + 2, y1 - 2), rng.integer(x0 + 2, x1 - 2)) = cv::Vec3b(200, 200, 198);
      cv::line(img, {x0, y0}, {x1 - 1, y0}, {175, 175, 175}, 1);
      cv::line(img, {x0, y0}, {x0, y1 - 1}, {175, 175, 175}, 1);
    }
  addNoise(img, rng, 2, 2, 6, 6);
  return toCore(img);
}

core::ImageU8 paintTexture(const std::string& paint, std::uint64_t seed, int widthPx, int heightPx, int baseboardPx) {
  Random rng(seed);
  cv::Scalar base{236, 234, 228};
  if (paint == "beige") base = {225, 210, 180};
  else if (paint == "grey") base = {185, 188, 190};
  else if (paint == "blue") base = {165, 190, 215};
  else if (paint == "green") base = {180, 210, 175};
  cv::Mat img(heightPx, widthPx, CV_8UC3, base);
  addNoise(img, rng, 7, 3, 12, 10);
  // Occasional scuffs and marks, so even plain walls give a feature tracker something to hold on to.
  for (int i = widthPx * heightPx / 4000; i > 0; --i) {
    const cv::Point p(rng.integer(2, widthPx - 3), rng.integer(heightPx / 3, heightPx - baseboardPx - 3));
    cv::circle(img, p, rng.integer(1, 2), base * 0.8, cv::FILLED, cv::LINE_AA);
  }
  if (baseboardPx > 0) {
    cv::rectangle(img, cv::Point(0, heightPx - baseboardPx), cv::Point(widthPx - 1, heightPx - 1), {95, 88, 80},
                  cv::FILLED);
    cv::line(img, {0, heightPx - baseboardPx}, {widthPx - 1, heightPx - baseboardPx}, {60, 55, 50}, 1);
  }
  return toCore(img);
}

core::ImageU8 decorationTexture(const std::string& style, std::uint64_t seed, int widthPx, int heightPx) {
  Random rng(seed);
  cv::Mat img(heightPx, widthPx, CV_8UC3, cv::Scalar(240, 240, 240));
  if (style == "picture") drawPicture(img, rng);
  else if (style == "checkerboard") drawCheckerboard(img, rng);
  else if (style == "text") drawTextNotice(img, rng);
  else drawPoster(img, rng);
  // A frame, as posters and pictures have.
  const int frame = std::max(2, std::min(widthPx, heightPx) / 40);
  cv::rectangle(img, {0, 0}, {widthPx - 1, heightPx - 1}, style == "picture" ? cv::Scalar(90, 60, 35) : cv::Scalar(40, 40, 45),
                frame);
  return toCore(img);
}

core::ImageU8 arucoImage(const std::string& dictionary, int id, int modulePixels) {
  if (dictionary != "DICT_4X4_50" || id < 0 || id >= 50 || modulePixels <= 0) return {};
  const cv::Ptr<cv::aruco::Dictionary> dict = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
  const int modules = dict->markerSize + 2;
  cv::Mat marker, padded;
  cv::aruco::drawMarker(dict, id, modules * modulePixels, marker, 1);
  cv::copyMakeBorder(marker, padded, modulePixels, modulePixels, modulePixels, modulePixels, cv::BORDER_CONSTANT,
                     cv::Scalar(255));
  return toCore(padded);
}

}  // namespace bsvr::building
