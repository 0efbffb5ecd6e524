// app: what `bsvr render` and `bsvr view` show — the models, clouds and markers found in what the
// user named (a .glb/.gltf/.obj/... model, a .ply cloud, or a map folder), uploaded to a renderer.
#pragma once
#include <glm/vec2.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Mesh.h"
#include "bsvr/core/PointCloud.h"
#include "bsvr/core/Result.h"
#include "bsvr/render/Context.h"
#include "bsvr/render/Renderer.h"

namespace bsvr::app {

struct MarkerPose {
  int id = 0;
  glm::vec3 position{0.0f};
};

// A fire of a simulation run at the moment shown: where, how big (from its heat release rate).
struct FireFx {
  glm::vec3 position{0.0f};
  float hrrKw = 0.0f;
};
// A room's hot smoke layer at the moment shown: from the interface up to the ceiling.
struct SmokeFx {
  glm::vec3 lo{0.0f}, hi{0.0f};
  float extinctionPerM = 0.0f;
};

struct SceneContent {
  std::vector<std::pair<std::string, core::Model>> models;  // source name, model
  std::vector<std::pair<std::string, core::PointCloud>> clouds;
  glm::mat4 cloudTransform{1.0f};   // a run's ground displacement moves the map's clouds too
  std::vector<MarkerPose> markers;  // from markers.json in a map folder
  std::vector<FireFx> fires;        // a simulation run at --time
  std::vector<SmokeFx> smoke;
  double time = 0.0;                // the run's sample shown
  glm::vec3 lo{0.0f}, hi{0.0f};     // bounds of everything
};

// A file: .glb/.gltf (tinygltf), .ply (a cloud; a PLY with faces is read as a mesh), other mesh
// formats through assimp. A folder: every model and cloud at its top level, plus markers.json; a
// `bsvr simulate` run folder (run.json): its map and targets as they were at `time` (default: the
// end), with the fires and smoke layers of that moment. A .json: a scene.json (`bsvr place`).
core::Result<SceneContent> loadScene(const std::filesystem::path& input, std::optional<double> time = std::nullopt);

struct UploadedScene {
  std::vector<render::ModelHandle> models;
  std::vector<render::CloudHandle> clouds;
  glm::mat4 cloudTransform{1.0f};
  std::vector<MarkerPose> markers;
  std::vector<FireFx> fires;
  std::vector<SmokeFx> smoke;
  float time = 0.0f;
};
core::Result<UploadedScene> uploadScene(render::Renderer& renderer, const SceneContent& scene);
void drawScene(render::Renderer& renderer, const UploadedScene& scene, float pointSize);

// An offscreen (OSMesa) context with a renderer on it, for batch images.
struct OffscreenRenderer {
  std::unique_ptr<render::OffscreenContext> context;
  std::unique_ptr<render::Renderer> renderer;
};
core::Result<OffscreenRenderer> createOffscreenRenderer(int width, int height);

// "1.5,2,3" -> vec3; "1280x720" -> width, height.
core::Result<glm::vec3> parseVec3(const std::string& text, const std::string& option);
core::Result<glm::dvec2> parseVec2(const std::string& text, const std::string& option);
core::Result<std::pair<int, int>> parseSize(const std::string& text, const std::string& option);

}  // namespace bsvr::app
