// mapping/route: route.json reading and writing. See RouteJson.h.
#include "bsvr/mapping/route/RouteJson.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <system_error>

namespace bsvr::mapping {

namespace {

using nlohmann::json;

json optionsJson(const RouteOptions& o) {
  return {{"wall_distance", o.wallDistance},
          {"node_spacing", o.nodeSpacing},
          {"reachable_distance", o.reachableDistance},
          {"robot_radius", o.robotRadius},
          {"centre_tolerance", o.centreTolerance},
          {"centre_min_angle_deg", o.centreMinAngleDeg},
          {"min_centre_line_length", o.minCentreLineLength},
          {"unknown_is_wall", o.unknownIsWall},
          {"camera_range", o.cameraRange},
          {"camera_min_range", o.cameraMinRange},
          {"camera_horizontal_fov_deg", o.cameraHorizontalFov},
          {"coverage_sample_step", o.coverageSampleStep},
          {"coverage_turn_step_deg", o.coverageTurnStep}};
}

}  // namespace

core::Status writeRouteJson(const RouteGraph& graph, const Route& route, const std::filesystem::path& path) {
  json j;
  j["version"] = 1;
  json nodes = json::array();
  for (const auto& n : graph.nodes)
    nodes.push_back({{"id", n.id},
                     {"type", toString(n.type)},
                     {"position", {n.position.x, n.position.y}},
                     {"line", n.line},
                     {"island", n.island},
                     {"wall_distance", n.wallDistance}});
  j["nodes"] = std::move(nodes);
  json edges = json::array();
  for (const auto& e : graph.edges) edges.push_back({{"a", e.a}, {"b", e.b}, {"type", toString(e.type)}});
  j["edges"] = std::move(edges);
  j["route"] = route.nodes;
  json rp = json::array();
  for (const auto& p : route.positions) rp.push_back({p.x, p.y});
  j["route_positions"] = std::move(rp);
  j["reverse_from"] = route.reverseFrom;
  j["length_m"] = route.length;
  j["island"] = route.island;
  j["passed_by"] = route.passedBy;
  j["unvisited"] = route.unvisited;
  json islands = json::array();
  for (const auto& i : graph.islands)
    islands.push_back({{"id", i.id},
                       {"cells", i.cellCount},
                       {"area_m2", i.area},
                       {"min", {i.min.x, i.min.y}},
                       {"max", {i.max.x, i.max.y}},
                       {"nodes", i.nodeCount}});
  j["islands"] = std::move(islands);
  j["options"] = optionsJson(graph.options);

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return core::fail("mapping::writeRouteJson(): {}: cannot open for writing", tmp.string());
    out << j.dump(1) << '\n';
    out.close();
    if (!out) return core::fail("mapping::writeRouteJson(): {}: write failed", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return core::fail("mapping::writeRouteJson(): {}: cannot rename the temporary file: {}", path.string(),
                      ec.message());
  }
  return {};
}

core::Result<RouteFile> readRouteJson(const std::filesystem::path& path) {
  const std::string p = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) return core::fail("mapping::readRouteJson(): {}: cannot open", p);
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    return core::fail("mapping::readRouteJson(): {}: not JSON: {}", p, e.what());
  }
  std::string field = "version";
  try {
    if (!j.is_object() || j.value("version", 0) != 1)
      return core::fail("mapping::readRouteJson(): {}: field 'version': expected 1", p);
    RouteFile f;
    field = "nodes";
    const auto& nodes = j.at("nodes");
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      field = "nodes[" + std::to_string(k) + "]";
      const auto& jn = nodes[k];
      RouteNode n;
      n.id = jn.at("id").get<int>();
      if (n.id != static_cast<int>(k))
        return core::fail("mapping::readRouteJson(): {}: {}: id {} where {} was expected", p, field, n.id, k);
      const std::string t = jn.at("type").get<std::string>();
      if (t == "A") n.type = RouteNodeType::A;
      else if (t == "B") n.type = RouteNodeType::B;
      else if (t == "C") n.type = RouteNodeType::C;
      else return core::fail("mapping::readRouteJson(): {}: {}: type '{}' is not A, B or C", p, field, t);
      const auto pos = jn.at("position").get<std::vector<double>>();
      if (pos.size() != 2) return core::fail("mapping::readRouteJson(): {}: {}: position needs 2 numbers", p, field);
      n.position = {pos[0], pos[1]};
      n.line = jn.value("line", -1);
      n.island = jn.value("island", -1);
      n.wallDistance = jn.value("wall_distance", 0.0);
      f.graph.nodes.push_back(n);
    }
    const int nn = static_cast<int>(f.graph.nodes.size());
    const auto& edges = j.at("edges");
    for (std::size_t k = 0; k < edges.size(); ++k) {
      field = "edges[" + std::to_string(k) + "]";
      RouteEdge e;
      e.a = edges[k].at("a").get<int>();
      e.b = edges[k].at("b").get<int>();
      if (e.a < 0 || e.b < 0 || e.a >= nn || e.b >= nn || e.a == e.b)
        return core::fail("mapping::readRouteJson(): {}: {}: node ids {}, {} not two of the {} nodes", p, field, e.a,
                          e.b, nn);
      const std::string t = edges[k].at("type").get<std::string>();
      if (t == "adjacent") e.type = RouteEdgeType::Adjacent;
      else if (t == "reachable") e.type = RouteEdgeType::Reachable;
      else return core::fail("mapping::readRouteJson(): {}: {}: type '{}' is not adjacent or reachable", p, field, t);
      e.length = glm::length(f.graph.nodes[e.a].position - f.graph.nodes[e.b].position);
      f.graph.edges.push_back(e);
    }
    field = "route";
    f.route.nodes = j.at("route").get<std::vector<int>>();
    for (int id : f.route.nodes)
      if (id < -1 || id >= nn)
        return core::fail("mapping::readRouteJson(): {}: field 'route': node id {} out of range", p, id);
    field = "route_positions";
    if (j.contains("route_positions")) {
      for (const auto& q : j.at("route_positions")) {
        const auto v = q.get<std::vector<double>>();
        if (v.size() != 2) return core::fail("mapping::readRouteJson(): {}: route_positions: need [x, y]", p);
        f.route.positions.push_back({v[0], v[1]});
      }
      if (f.route.positions.size() != f.route.nodes.size())
        return core::fail("mapping::readRouteJson(): {}: route_positions: {} entries for {} route nodes", p,
                          f.route.positions.size(), f.route.nodes.size());
    } else {
      for (int id : f.route.nodes) {
        if (id < 0) return core::fail("mapping::readRouteJson(): {}: route: via point without route_positions", p);
        f.route.positions.push_back(f.graph.nodes[id].position);
      }
    }
    field = "reverse_from";
    f.route.reverseFrom = j.at("reverse_from").get<std::size_t>();
    if (!f.route.nodes.empty() && f.route.reverseFrom >= f.route.nodes.size())
      return core::fail("mapping::readRouteJson(): {}: reverse_from {} beyond the route's {} nodes", p,
                        f.route.reverseFrom, f.route.nodes.size());
    field = "length_m";
    f.route.length = j.at("length_m").get<double>();
    f.route.island = j.value("island", -1);
    if (j.contains("passed_by")) f.route.passedBy = j.at("passed_by").get<std::vector<int>>();
    if (j.contains("unvisited")) f.route.unvisited = j.at("unvisited").get<std::vector<int>>();
    field = "islands";
    if (j.contains("islands"))
      for (const auto& ji : j.at("islands")) {
        RouteIsland i;
        i.id = ji.at("id").get<int>();
        i.cellCount = ji.at("cells").get<std::size_t>();
        i.area = ji.at("area_m2").get<double>();
        const auto lo = ji.at("min").get<std::vector<double>>(), hi = ji.at("max").get<std::vector<double>>();
        if (lo.size() != 2 || hi.size() != 2) return core::fail("mapping::readRouteJson(): {}: islands: min/max need [x, y]", p);
        i.min = {lo[0], lo[1]};
        i.max = {hi[0], hi[1]};
        i.nodeCount = ji.value("nodes", 0);
        f.graph.islands.push_back(i);
      }
    field = "options";
    if (j.contains("options")) {
      const auto& o = j.at("options");
      RouteOptions& r = f.graph.options;
      r.wallDistance = o.value("wall_distance", r.wallDistance);
      r.nodeSpacing = o.value("node_spacing", r.nodeSpacing);
      r.reachableDistance = o.value("reachable_distance", r.reachableDistance);
      r.robotRadius = o.value("robot_radius", r.robotRadius);
      r.centreTolerance = o.value("centre_tolerance", r.centreTolerance);
      r.centreMinAngleDeg = o.value("centre_min_angle_deg", r.centreMinAngleDeg);
      r.minCentreLineLength = o.value("min_centre_line_length", r.minCentreLineLength);
      r.unknownIsWall = o.value("unknown_is_wall", r.unknownIsWall);
      r.cameraRange = o.value("camera_range", r.cameraRange);
      r.cameraMinRange = o.value("camera_min_range", r.cameraMinRange);
      r.cameraHorizontalFov = o.value("camera_horizontal_fov_deg", r.cameraHorizontalFov);
      r.coverageSampleStep = o.value("coverage_sample_step", r.coverageSampleStep);
      r.coverageTurnStep = o.value("coverage_turn_step_deg", r.coverageTurnStep);
    }
    return f;
  } catch (const std::exception& e) {
    return core::fail("mapping::readRouteJson(): {}: field '{}': {}", p, field, e.what());
  }
}

}  // namespace bsvr::mapping
