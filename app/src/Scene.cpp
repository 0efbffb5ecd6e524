#include "Scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>

#include "bsvr/core/Log.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/io/MeshImport.h"
#include "bsvr/io/Ply.h"
#include "bsvr/scene/Scene.h"
#include "bsvr/scene/TargetModel.h"

namespace bsvr::app {
namespace fs = std::filesystem;

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool isModelExtension(const std::string& ext) {
  static const char* known[] = {".glb", ".gltf", ".obj", ".fbx", ".dae", ".stl", ".3ds", ".off"};
  return std::any_of(std::begin(known), std::end(known), [&](const char* k) { return ext == k; });
}

// A PLY header that declares faces is a mesh, otherwise a point cloud.
bool plyHasFaces(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("end_header", 0) == 0) break;
    std::istringstream ss(line);
    std::string kw, element;
    long long count = 0;
    if (ss >> kw >> element >> count && kw == "element" && element == "face") return count > 0;
  }
  return false;
}

void grow(SceneContent& s, bool& any, const glm::vec3& lo, const glm::vec3& hi) {
  if (!any) {
    s.lo = lo;
    s.hi = hi;
    any = true;
  } else {
    s.lo = glm::min(s.lo, lo);
    s.hi = glm::max(s.hi, hi);
  }
}

core::Status loadFile(const fs::path& path, SceneContent& scene) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".ply" && !plyHasFaces(path)) {
    auto cloud = io::readPly(path);
    if (!cloud) return cloud.error();
    spdlog::info("loaded {}: {} points", path.string(), cloud->size());
    scene.clouds.emplace_back(path.filename().string(), std::move(*cloud));
    return {};
  }
  if (ext == ".ply" || isModelExtension(ext)) {
    auto model = (ext == ".glb" || ext == ".gltf") ? io::readGltf(path) : io::readMesh(path);
    if (!model) return model.error();
    spdlog::info("loaded {}: {} nodes, {} triangles", path.string(), model->nodes.size(), model->triangleCount());
    scene.models.emplace_back(path.filename().string(), std::move(*model));
    return {};
  }
  return core::fail("bsvr: {}: unsupported file type '{}' (expected .glb, .gltf, .ply, .obj, .fbx, .dae, .stl)",
                    path.string(), ext);
}

core::Status loadMarkers(const fs::path& path, SceneContent& scene) {
  std::ifstream in(path);
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    for (const auto& m : j.at("markers")) {
      const auto& p = m.at("position");
      scene.markers.push_back({m.at("id").get<int>(), glm::vec3(p.at(0).get<float>(), p.at(1).get<float>(),
                                                                p.at(2).get<float>())});
    }
  } catch (const nlohmann::json::exception& e) {
    return core::fail("bsvr: {}: {}", path.string(), e.what());
  }
  return {};
}

// A map bundle folder: polygons.glb with residual.ply when `bsvr polygonize` has run (the simplified
// map; the full cloud would hide it), else cloud.ply; other models and clouds at its top level too.
core::Status loadMapFolder(const fs::path& dir, SceneContent& scene) {
  const bool polygons = fs::exists(dir / "polygons.glb");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = lower(e.path().extension().string());
    if (!e.is_regular_file() || !(ext == ".ply" || isModelExtension(ext))) continue;
    if (polygons && e.path().filename() == "cloud.ply") continue;
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files)
    if (core::Status s = loadFile(f, scene); !s) return s.error();
  if (fs::exists(dir / "markers.json"))
    if (core::Status s = loadMarkers(dir / "markers.json", scene); !s) return s.error();
  if (scene.models.empty() && scene.clouds.empty())
    return core::fail("bsvr: {}: folder holds no model (.glb/.gltf/...) or cloud (.ply)", dir.string());
  return {};
}

// scene.json: its map bundle, and every target's model, normalised and placed at its pose.
core::Status loadSceneFile(const fs::path& path, SceneContent& content) {
  auto s = scene::readScene(path);
  if (!s) return s.error();
  std::error_code ec;
  if (!fs::is_directory(s->mapDir, ec))
    return core::fail("bsvr: {}: map: no such folder {}", path.string(), s->mapDir.string());
  if (core::Status st = loadMapFolder(s->mapDir, content); !st) return st.error();
  for (const scene::PlacedTarget& t : s->targets) {
    auto prepared = scene::prepareTarget(t.spec);
    if (!prepared) return core::fail("bsvr: {}: target {}: {}", path.string(), t.id, prepared.message());
    core::Model model = std::move(prepared->model);
    for (int root : model.roots) model.nodes[root].local = glm::mat4(t.pose.toMatrix()) * model.nodes[root].local;
    content.models.emplace_back(t.id, std::move(model));
  }
  spdlog::info("loaded {}: map {} and {} targets", path.string(), s->mapDir.string(), s->targets.size());
  return {};
}

}  // namespace

core::Result<SceneContent> loadScene(const fs::path& input) {
  SceneContent scene;
  std::error_code ec;
  if (!fs::exists(input, ec)) return core::fail("bsvr: {}: no such file or folder", input.string());
  if (fs::is_directory(input)) {
    if (core::Status s = loadMapFolder(input, scene); !s) return s.error();
  } else if (lower(input.extension().string()) == ".json") {
    if (core::Status s = loadSceneFile(input, scene); !s) return s.error();
  } else {
    if (core::Status s = loadFile(input, scene); !s) return s.error();
  }
  bool any = false;
  for (const auto& [name, model] : scene.models) {
    const core::Mesh flat = model.flatten();
    glm::vec3 lo, hi;
    if (flat.bounds(lo, hi)) grow(scene, any, lo, hi);
  }
  for (const auto& [name, cloud] : scene.clouds) {
    glm::vec3 lo, hi;
    if (cloud.bounds(lo, hi)) grow(scene, any, lo, hi);
  }
  if (!any) return core::fail("bsvr: {}: nothing to draw (no vertices or points)", input.string());
  return scene;
}

core::Result<UploadedScene> uploadScene(render::Renderer& renderer, const SceneContent& scene) {
  UploadedScene up;
  for (const auto& [name, model] : scene.models) {
    auto h = renderer.upload(model);
    if (!h) return core::fail("bsvr: {}: {}", name, h.message());
    up.models.push_back(*h);
  }
  for (const auto& [name, cloud] : scene.clouds) {
    auto h = renderer.upload(cloud);
    if (!h) return core::fail("bsvr: {}: {}", name, h.message());
    up.clouds.push_back(*h);
  }
  up.markers = scene.markers;
  return up;
}

void drawScene(render::Renderer& renderer, const UploadedScene& scene, float pointSize) {
  for (const auto& m : scene.models) renderer.draw(m);
  render::PointStyle style;
  style.sizePixels = pointSize;
  for (const auto& c : scene.clouds) renderer.draw(c, glm::mat4(1.0f), style);
  for (const auto& m : scene.markers) renderer.drawMarker(m.position + glm::vec3(0, 0, 0.02f), 0.15f, {255, 40, 40, 255});
}

core::Result<OffscreenRenderer> createOffscreenRenderer(int width, int height) {
  OffscreenRenderer out;
  auto context = render::OffscreenContext::create(width, height);
  if (!context) return context.error();
  out.context = std::move(*context);
  auto renderer = render::Renderer::create(*out.context);
  if (!renderer) return renderer.error();
  out.renderer = std::move(*renderer);
  return out;
}

core::Result<glm::vec3> parseVec3(const std::string& text, const std::string& option) {
  glm::vec3 v;
  char c1 = 0, c2 = 0;
  std::istringstream ss(text);
  if (!(ss >> v.x >> c1 >> v.y >> c2 >> v.z) || c1 != ',' || c2 != ',' || !ss.eof() ||
      !std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    return core::fail("bsvr: {} '{}': expected three numbers X,Y,Z", option, text);
  return v;
}

core::Result<glm::dvec2> parseVec2(const std::string& text, const std::string& option) {
  glm::dvec2 v;
  char c = 0;
  std::istringstream ss(text);
  if (!(ss >> v.x >> c >> v.y) || c != ',' || !ss.eof() || !std::isfinite(v.x) || !std::isfinite(v.y))
    return core::fail("bsvr: {} '{}': expected two numbers X,Y", option, text);
  return v;
}

core::Result<std::pair<int, int>> parseSize(const std::string& text, const std::string& option) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream ss(text);
  if (!(ss >> w >> x >> h) || (x != 'x' && x != 'X') || !ss.eof() || w < 1 || h < 1 || w > 16384 || h > 16384)
    return core::fail("bsvr: {} '{}': expected WIDTHxHEIGHT, e.g. 1280x720 (1..16384)", option, text);
  return std::pair{w, h};
}

}  // namespace bsvr::app
