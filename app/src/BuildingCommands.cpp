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
#include "bsvr/render/Context.h"
#include "bsvr/render/Renderer.h"

namespace bsvr::app {
namespace fs = std::filesystem;

namespace {
int error(const std::string& message) {
  std::fprintf(stderr, "%s\n", message.c_str());
  return 1;
}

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
  auto context = render::OffscreenContext::create(w, h);
  if (!context) return error("bsvr demo: " + context.message());
  auto renderer = render::Renderer::create(**context);
  if (!renderer) return error("bsvr demo: " + renderer.message());
  auto uploaded = uploadScene(**renderer, *scene);
  if (!uploaded) return error(uploaded.message());

  struct View {
    std::string name;
    render::Camera camera;
  };
  std::vector<View> views;
  views.push_back({"top", render::Camera::topDown(scene->lo, scene->hi, aspect)});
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
    (*renderer)->beginFrame(v.camera, glm::vec4(0.18f, 0.19f, 0.21f, 1.0f));
    drawScene(**renderer, *uploaded, 2.0f);
    (*renderer)->endFrame();
    const fs::path file = overviewDir / (v.name + ".png");
    if (core::Status s = io::writePng((*renderer)->readPixels(), file); !s) return error(s.message());
    spdlog::info("  {}", file.string());
  }
  const fs::path gridPng = overviewDir / "grid.png";
  if (core::Status s = io::writePng(gridImage(generated->grid), gridPng); !s) return error(s.message());
  spdlog::info("  {}", gridPng.string());
  std::printf("bsvr demo: done. Ground truth in %s, %zu overview images in %s\n", buildingDir.string().c_str(),
              views.size() + 1, overviewDir.string().c_str());
  return 0;
}

}  // namespace bsvr::app
