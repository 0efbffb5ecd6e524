// mapping/route: the picture of the paper's figures 3-5: traversable space coloured by the distance
// to the wall (dark near walls, light blue far away), walls black, unknown grey, free but too near an
// obstacle dark slate; adjacent edges red, reachable edges blue, A nodes red, B green, C yellow, and the
// route on top as a polyline whose colour runs from white (start) through orange to magenta (end of
// the reverse pass), with arrows. North up: grid row 0 is the bottom row of the image.
#pragma once
#include "bsvr/core/Image.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteGraph.h"

namespace bsvr::mapping {

struct RouteImageOptions {
  int scale = 2;             // image pixels per grid cell
  bool drawReachable = true;
  bool drawRoute = true;
};

// RGB8, (grid.width * scale) x (grid.height * scale). The graph must come from buildRouteGraph on
// this grid (its per-cell fields are used).
core::ImageU8 drawRoute(const core::OccupancyGrid& grid, const RouteGraph& graph, const Route& route,
                        const RouteImageOptions& options = {});
inline core::ImageU8 drawRoute(const core::OccupancyGrid& grid, const RouteGraph& graph, const Route& route, int scale) {
  RouteImageOptions options;
  options.scale = scale;
  return drawRoute(grid, graph, route, options);
}
// The coverage picture: seen wall cells green, unseen wall cells red, the route grey.
struct CoverageResult;
core::ImageU8 drawCoverage(const core::OccupancyGrid& grid, const Route& route, const CoverageResult& coverage,
                           int scale = 2);

}  // namespace bsvr::mapping
