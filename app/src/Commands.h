// app: one function per subcommand; each returns the process exit code (0 ok, 1 error in the input
// or the work, 2 environment problem such as no display) after printing one clear message on error.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace bsvr::app {

struct GenerateArgs {
  std::filesystem::path description;
  std::filesystem::path out;
  double resolution = 0.05;
  double laserHeight = 0.25;
};
int runBuildingGenerate(const GenerateArgs& args);
int runBuildingModels(const std::filesystem::path& out);

struct RenderArgs {
  std::filesystem::path input;
  std::optional<std::string> eye, target;
  std::string size = "1280x720";
  std::filesystem::path out = "render.png";
  float fov = 60.0f;
  bool top = false;
  float pointSize = 2.0f;
};
int runRender(const RenderArgs& args);

struct ViewArgs {
  std::filesystem::path input;
  std::string size = "1280x720";
  float pointSize = 2.0f;
  double seconds = 0.0;  // > 0: close after this long (smoke tests)
};
int runView(const ViewArgs& args);

struct DemoArgs {
  std::filesystem::path building;
  std::filesystem::path out = "out/demo";
  std::string size = "1280x960";
};
int runDemo(const DemoArgs& args);

// The sample building shipped with the sources (assets/buildings/office).
std::filesystem::path defaultBuilding();

}  // namespace bsvr::app
