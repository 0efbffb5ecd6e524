// mapping/route: route.json, the graph and the route as one file:
// {"version":1, "nodes":[{"id":0,"type":"A","position":[x,y]},...],
//  "edges":[{"a":0,"b":1,"type":"adjacent"|"reachable"},...], "route":[ids...], "route_positions":[[x,y],...],
//  "reverse_from":k, "length_m":L, "island":i, "islands":[{"id","cells","area_m2","min","max","nodes"}],
//  "options":{...}}. Written via a temporary file renamed at the end.
#pragma once
#include <filesystem>

#include "bsvr/core/Result.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteGraph.h"

namespace bsvr::mapping {

struct RouteFile {
  RouteGraph graph;  // nodes, edges, islands, options (no per-cell fields)
  Route route;
};

core::Status writeRouteJson(const RouteGraph& graph, const Route& route, const std::filesystem::path& path);
core::Result<RouteFile> readRouteJson(const std::filesystem::path& path);

}  // namespace bsvr::mapping
