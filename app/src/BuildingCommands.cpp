// app: `bsvr building generate`, `bsvr building models` and `bsvr demo`.
#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <cstdio>

#include "Commands.h"
#include "Scene.h"
#include "bsvr/building/Description.h"
#include "bsvr/building/FurnitureModels.h"
#include "bsvr/building/GeneratedBuilding.h"
#include "bsvr/core/Log.h"
#include "bsvr/core/Progress.h"
#include "bsvr/io/Image.h"
#include "bsvr/mapping/route/Route.h"
#include "bsvr/mapping/route/RouteImage.h"
#include "bsvr/render/Context.h"
#include "bsvr/render/Renderer.h"

namespace bsvr::app {
namespace fs = std::filesystem;

namespace {

core::Result<building::GeneratedBuilding> generateBuilding(const fs::path& description, const fs::path& out,
                                                           const building::GenerateOptions& options) {
  auto desc = building::readDescription(description);
  if (!desc) return desc.error();
  core::ConsoleProgress progress;
  core::CancelOnSignal cancelOnCtrlC(progress);
  auto generated = building::generate(*desc, options, progress);
  if (!generated) return generated.error();
  if (core::Status s = building::writeGenerated(*generated, out, progress); !s) return s.error();
  return generated;
}

// The occupancy grid as an image (free white, occupied black, unknown grey), north up.
core::ImageU8 gridImage(const core::OccupancyGrid& grid) {
  core::ImageU8 img(grid.width(), grid.height(), 3, 0);
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      const core::CellState s = grid.state(x, y);
      const std::uint8_t v = s == core::CellState::Free ? 255 : s == core::CellState::Occupied ? 0 : 160;
      for (int c = 0; c < 3; ++c) img.at(x, grid.height() - 1 - y, c) = v;
    }
  return img;
}

// Dark caps over the occupied cells, drawn just above the walls in the plan view: from straight above
// a 0.1 m wall is a hairline in the wall's own paint, and a plan reads by its dark walls.
core::Mesh wallCaps(const core::OccupancyGrid& grid, float z) {
  core::Mesh caps;
  caps.name = "wall caps";
  core::Material m;
  m.baseColor = glm::vec4(0.03f, 0.03f, 0.035f, 1.0f);
  caps.materials.push_back(m);
  const float r = static_cast<float>(grid.resolution());
  for (int y = 0; y < grid.height(); ++y)
    for (int x = 0; x < grid.width(); ++x) {
      if (grid.state(x, y) != core::CellState::Occupied) continue;
      const glm::dvec2 c = grid.cellCentre(x, y);
      const auto base = static_cast<std::uint32_t>(caps.positions.size());
      for (const glm::vec2 d : {glm::vec2(-0.5f, -0.5f), glm::vec2(0.5f, -0.5f), glm::vec2(0.5f, 0.5f), glm::vec2(-0.5f, 0.5f)}) {
        caps.positions.emplace_back(static_cast<float>(c.x) + d.x * r, static_cast<float>(c.y) + d.y * r, z);
        caps.normals.emplace_back(0.0f, 0.0f, 1.0f);
      }
      for (std::uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) caps.indices.push_back(base + i);
    }
  return caps;
}
}  // namespace

fs::path defaultBuilding() { return fs::path(BSVR_SOURCE_DIR) / "assets/buildings/office"; }

int runBuildingGenerate(const GenerateArgs& args) {
  building::GenerateOptions options;
  options.gridResolution = args.resolution;
  options.laserHeight = args.laserHeight;
  auto generated = generateBuilding(args.description, args.out, options);
  if (!generated) return error(generated.message());
  spdlog::info("wrote {}: truth.glb ({} triangles), grid.pgm/.yaml ({}x{} cells), markers.json ({} markers)",
               args.out.string(), generated->truth.triangleCount(), generated->grid.width(), generated->grid.height(),
               generated->markers.size());
  return 0;
}

int runBuildingModels(const fs::path& out) {
  if (core::Status s = building::writeSampleModels(out); !s) return error(s.message());
  spdlog::info("wrote {}/chair.glb and {}/table.glb", out.string(), out.string());
  return 0;
}

int runDemo(const DemoArgs& args) {
  auto size = parseSize(args.size, "--size");
  if (!size) return error(size.message());
  const auto [w, h] = *size;
  const float aspect = static_cast<float>(w) / static_cast<float>(h);
  const fs::path buildingDir = args.out / "building";
  const fs::path overviewDir = args.out / "overview";

  spdlog::info("demo 1/3: generating the sample building from {}", args.building.string());
  auto generated = generateBuilding(args.building, buildingDir, {});
  if (!generated) return error(generated.message());
  if (core::Status s = building::writeSampleModels(buildingDir / "models"); !s) return error(s.message());

  spdlog::info("demo 2/3: loading {}", buildingDir.string());
  auto scene = loadScene(buildingDir);
  if (!scene) return error(scene.message());

  spdlog::info("demo 3/3: rendering overview images into {}", overviewDir.string());
  std::error_code ec;
  fs::create_directories(overviewDir, ec);
  if (ec) return error("bsvr demo: cannot create " + overviewDir.string() + ": " + ec.message());
  auto offscreen = createOffscreenRenderer(w, h);
  if (!offscreen) return error("bsvr demo: " + offscreen.message());
  render::Renderer& renderer = *offscreen->renderer;
  auto uploaded = uploadScene(renderer, *scene);
  if (!uploaded) return error(uploaded.message());

  auto caps = renderer.upload(wallCaps(generated->grid, static_cast<float>(generated->boundsMax.z) + 0.01f));
  if (!caps) return error("bsvr demo: " + caps.message());

  struct View {
    std::string name;
    render::Camera camera;
    bool plan = false;
  };
  std::vector<View> views;
  views.push_back({"top", render::Camera::topDown(scene->lo, scene->hi, aspect), true});
  views.push_back({"bird", render::Camera::lookAtBox(scene->lo, scene->hi, glm::vec3(0.7f, 1.0f, -1.1f), aspect, 45.0f)});
  views.push_back({"bird_south", render::Camera::lookAtBox(scene->lo, scene->hi, glm::vec3(-0.6f, -1.0f, -1.1f), aspect, 45.0f)});
  // One eye-level view per room: from near one corner towards the opposite one.
  for (const building::RoomInfo& room : generated->rooms) {
    const glm::dvec2 span = room.max - room.min;
    const glm::dvec2 inset = glm::min(glm::dvec2(0.45), 0.25 * span);
    render::Camera c;
    c.eye = glm::vec3(glm::vec2(room.min + inset), 1.6f);
    c.target = glm::vec3(glm::vec2(room.max - inset), 1.1f);
    c.fovYDegrees = 70.0f;
    c.nearPlane = 0.05f;
    c.farPlane = 100.0f;
    views.push_back({"room_" + room.name, c});
  }
  for (const View& v : views) {
    renderer.beginFrame(v.camera, glm::vec4(0.18f, 0.19f, 0.21f, 1.0f));
    drawScene(renderer, *uploaded, 2.0f);
    if (v.plan) renderer.draw(*caps);
    renderer.endFrame();
    const fs::path file = overviewDir / (v.name + ".png");
    if (core::Status s = io::writePng(renderer.readPixels(), file); !s) return error(s.message());
    spdlog::info("  {}", file.string());
  }
  const fs::path gridPng = overviewDir / "grid.png";
  if (core::Status s = io::writePng(gridImage(generated->grid), gridPng); !s) return error(s.message());
  spdlog::info("  {}", gridPng.string());

  // The paper's data-collection route on the ideal grid (figures 3-5), as `bsvr route` draws it.
  mapping::RouteOptions routeOptions;
  core::SilentProgress routeProgress;
  auto graph = mapping::buildRouteGraph(generated->grid, routeOptions, routeProgress);
  if (!graph) return error(graph.message());
  auto route = mapping::planRoute(*graph, generated->grid, std::nullopt, routeOptions);
  if (!route) return error(route.message());
  const fs::path routePng = overviewDir / "route.png";
  if (core::Status s = io::writePng(mapping::drawRoute(generated->grid, *graph, *route), routePng); !s)
    return error(s.message());
  spdlog::info("  {} ({} stops, {:.0f} m with the reverse pass)", routePng.string(), route->nodes.size(), route->length);
  std::printf("bsvr demo: done. Ground truth in %s, %zu overview images in %s\n", buildingDir.string().c_str(),
              views.size() + 2, overviewDir.string().c_str());
  return 0;
}

}  // namespace bsvr::app
