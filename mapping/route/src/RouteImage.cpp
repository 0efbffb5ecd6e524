// mapping/route: pictures of the graph, the route and the coverage. See RouteImage.h.
#include "bsvr/mapping/route/RouteImage.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "GridFrame.h"
#include "bsvr/mapping/route/Coverage.h"

namespace bsvr::mapping {

namespace {

// Colours are RGB (the Mat is handed back as RGB8 without conversion).
cv::Scalar rgb(int r, int g, int b) { return cv::Scalar(r, g, b); }

core::ImageU8 toImage(const cv::Mat& m) {
  core::ImageU8 out(m.cols, m.rows, 3);
  for (int y = 0; y < m.rows; ++y) std::copy_n(m.ptr<std::uint8_t>(y), m.cols * 3, &out.at(0, y));
  return out;
}

struct Canvas {
  const detail::GridFrame& f;
  int scale;
  cv::Point px(const glm::dvec2& world) const {
    const glm::dvec2 g = f.toGrid(world);
    return {static_cast<int>(std::lround(g.x / f.res * scale)),
            static_cast<int>(std::lround((f.h - g.y / f.res) * scale))};
  }
};

cv::Mat background(const core::OccupancyGrid& grid, const RouteGraph* graph, int scale, double wallDistance) {
  const int W = grid.width(), H = grid.height();
  const auto st = detail::cellStates(grid);
  cv::Mat cells(H, W, CV_8UC3);
  const bool withField = graph && graph->wallDistance.size() == grid.cellCount();
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = grid.index(x, y);
      cv::Vec3b c;
      if (st[i] == detail::kOccupied) c = {0, 0, 0};
      else if (st[i] == detail::kUnknown) c = {150, 150, 150};
      else if (!withField) c = {235, 235, 235};
      else if (!graph->traversable(x, y)) c = {55, 60, 75};
      else {
        // Dark near the wall to light blue far away; a step where the A boundary lies.
        const double d = graph->wallDistance[i];
        const double t = std::clamp(d / (2.5 * wallDistance), 0.0, 1.0);
        const double lift = d >= wallDistance ? 25 : 0;
        c = {static_cast<std::uint8_t>(std::min(255.0, 25 + 150 * t + lift)),
             static_cast<std::uint8_t>(std::min(255.0, 45 + 170 * t + lift)),
             static_cast<std::uint8_t>(std::min(255.0, 95 + 150 * t + lift))};
      }
      cells.at<cv::Vec3b>(H - 1 - y, x) = c;
    }
  cv::Mat out;
  cv::resize(cells, out, cv::Size(W * scale, H * scale), 0, 0, cv::INTER_NEAREST);
  return out;
}

void drawPolyline(cv::Mat& img, const Canvas& cv, const Route& route, int thick) {
  const std::size_t n = route.positions.size();
  for (std::size_t k = 0; k + 1 < n; ++k) {
    // White at the start through orange to magenta at the end of the reverse pass.
    const double t = n > 1 ? static_cast<double>(k) / static_cast<double>(n - 1) : 0.0;
    const cv::Scalar c = t < 0.5 ? rgb(255, static_cast<int>(255 - 200 * t * 2), static_cast<int>(255 - 255 * t * 2))
                                 : rgb(255, static_cast<int>(55 - 55 * (t - 0.5) * 2), static_cast<int>(255 * (t - 0.5) * 2));
    const cv::Point a = cv.px(route.positions[k]), b = cv.px(route.positions[k + 1]);
    cv::line(img, a, b, rgb(20, 20, 20), thick + 2, cv::LINE_AA);
    cv::line(img, a, b, c, thick, cv::LINE_AA);
  }
  // Arrows along the first pass show the direction of travel.
  for (std::size_t k = 0; k + 1 < n && k < route.reverseFrom; k += 4) {
    const cv::Point a = cv.px(route.positions[k]), b = cv.px(route.positions[k + 1]);
    const cv::Point m((a.x + b.x) / 2, (a.y + b.y) / 2);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    if (len < 6) continue;
    const cv::Point tip(m.x + static_cast<int>((b.x - a.x) * 0.25), m.y + static_cast<int>((b.y - a.y) * 0.25));
    cv::arrowedLine(img, m, tip, rgb(20, 20, 20), std::max(1, thick / 2), cv::LINE_AA, 0, 0.8);
  }
}

}  // namespace

core::ImageU8 drawRoute(const core::OccupancyGrid& grid, const RouteGraph& graph, const Route& route,
                        const RouteImageOptions& options) {
  if (grid.empty()) return {};
  const int scale = std::max(1, options.scale);
  const detail::GridFrame f(grid);
  const Canvas canvas{f, scale};
  cv::Mat img = background(grid, &graph, scale, graph.options.wallDistance);
  const int thin = std::max(1, scale / 2);
  if (options.drawReachable)
    for (const auto& e : graph.edges)
      if (e.type == RouteEdgeType::Reachable)
        cv::line(img, canvas.px(graph.nodes[e.a].position), canvas.px(graph.nodes[e.b].position), rgb(40, 110, 255),
                 1, cv::LINE_AA);
  for (const auto& e : graph.edges)
    if (e.type == RouteEdgeType::Adjacent)
      cv::line(img, canvas.px(graph.nodes[e.a].position), canvas.px(graph.nodes[e.b].position), rgb(230, 30, 30), thin,
               cv::LINE_AA);
  if (options.drawRoute) drawPolyline(img, canvas, route, std::max(2, scale));
  const int r = std::max(2, scale + 1);
  for (const auto& n : graph.nodes) {
    const cv::Scalar c = n.type == RouteNodeType::A   ? rgb(230, 20, 20)
                         : n.type == RouteNodeType::B ? rgb(20, 200, 40)
                                                      : rgb(255, 230, 0);
    cv::circle(img, canvas.px(n.position), n.type == RouteNodeType::A ? r : r + 1, c, cv::FILLED, cv::LINE_AA);
    cv::circle(img, canvas.px(n.position), n.type == RouteNodeType::A ? r : r + 1, rgb(0, 0, 0), 1, cv::LINE_AA);
  }
  if (options.drawRoute && !route.positions.empty())
    cv::circle(img, canvas.px(route.positions.front()), r + 3, rgb(255, 255, 255), 2, cv::LINE_AA);
  return toImage(img);
}

core::ImageU8 drawCoverage(const core::OccupancyGrid& grid, const Route& route, const CoverageResult& coverage,
                           int scale) {
  if (grid.empty()) return {};
  scale = std::max(1, scale);
  const detail::GridFrame f(grid);
  const Canvas canvas{f, scale};
  cv::Mat img = background(grid, nullptr, scale, 0.6);
  for (std::size_t k = 0; k + 1 < route.positions.size(); ++k)
    cv::line(img, canvas.px(route.positions[k]), canvas.px(route.positions[k + 1]), rgb(120, 120, 120),
             std::max(1, scale / 2), cv::LINE_AA);
  if (coverage.wallState.size() == grid.cellCount())
    for (int y = 0; y < grid.height(); ++y)
      for (int x = 0; x < grid.width(); ++x) {
        const std::uint8_t s = coverage.wallState[grid.index(x, y)];
        if (!s) continue;
        const int py = (grid.height() - 1 - y) * scale;
        cv::rectangle(img, cv::Rect(x * scale, py, scale, scale), s == 2 ? rgb(0, 170, 0) : rgb(230, 0, 0), cv::FILLED);
      }
  return toImage(img);
}

}  // namespace bsvr::mapping
