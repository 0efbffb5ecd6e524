// bsvr: Building-Scale VR. One binary, one subcommand per job; `bsvr <command> --help` for each.
#include <CLI/CLI.hpp>

#include <string>

#include "Commands.h"
#include "bsvr/core/Log.h"

int main(int argc, char** argv) {
  using namespace bsvr::app;
  CLI::App cli{"bsvr - Building-Scale VR: building capture, mapping and disaster drills"};
  cli.require_subcommand(1);
  cli.set_version_flag("--version", std::string("bsvr ") + BSVR_VERSION);
  std::string logLevel = "info";
  cli.add_option("--log-level", logLevel, "trace, debug, info, warn, error, off")->capture_default_str();

  // building generate / building models
  CLI::App* building = cli.add_subcommand("building", "Sample buildings: generate ground truth, furniture models");
  building->require_subcommand(1);
  GenerateArgs gen;
  CLI::App* generate = building->add_subcommand(
      "generate", "Generate truth.glb, grid.pgm/.yaml and markers.json from a building description");
  generate->add_option("description", gen.description, "building.json or a folder holding one")
      ->required()
      ->check(CLI::ExistingPath);
  generate->add_option("--out", gen.out, "output folder (replaced atomically)")->required();
  generate->add_option("--resolution", gen.resolution, "occupancy grid cell size, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 1.0));
  generate->add_option("--laser-height", gen.laserHeight, "height of the grid's cutting plane, metres")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 2.0));
  std::filesystem::path modelsOut;
  CLI::App* models = building->add_subcommand("models", "Write the procedural chair.glb and table.glb");
  models->add_option("--out", modelsOut, "output folder")->required();

  // render
  RenderArgs ren;
  CLI::App* render = cli.add_subcommand("render", "Render a model, point cloud or map folder offscreen to PNG");
  render->add_option("input", ren.input, "file.glb|file.gltf|file.ply|... or a map folder")->required();
  render->add_option("--eye", ren.eye, "camera position X,Y,Z (default: framing the scene)");
  render->add_option("--target", ren.target, "point looked at X,Y,Z (default: scene centre)");
  render->add_option("--size", ren.size, "image size WxH")->capture_default_str();
  render->add_option("--out", ren.out, "output PNG")->capture_default_str();
  render->add_option("--fov", ren.fov, "vertical field of view, degrees")->capture_default_str()->check(CLI::Range(1.0, 170.0));
  render->add_flag("--top", ren.top, "orthographic top-down overview (ignores --eye/--target)");
  render->add_option("--point-size", ren.pointSize, "point size in pixels")->capture_default_str()->check(CLI::Range(0.5, 64.0));

  // view
  ViewArgs view;
  CLI::App* viewCmd = cli.add_subcommand("view", "Open a window with a fly camera (WASD + mouse, Q/E down/up)");
  viewCmd->add_option("input", view.input, "file.glb|file.ply|... or a map folder")->required();
  viewCmd->add_option("--size", view.size, "window size WxH")->capture_default_str();
  viewCmd->add_option("--point-size", view.pointSize, "point size in pixels")->capture_default_str();
  viewCmd->add_option("--seconds", view.seconds, "close after this many seconds (0 = never)");

  // demo
  DemoArgs demo;
  demo.building = defaultBuilding();
  CLI::App* demoCmd = cli.add_subcommand("demo", "The main job on the embedded sample building");
  demoCmd->add_option("--building", demo.building, "building description")->capture_default_str();
  demoCmd->add_option("--out", demo.out, "output folder")->capture_default_str();
  demoCmd->add_option("--size", demo.size, "overview image size WxH")->capture_default_str();

  CLI11_PARSE(cli, argc, argv);
  bsvr::core::initLogging(logLevel);

  if (generate->parsed()) return runBuildingGenerate(gen);
  if (models->parsed()) return runBuildingModels(modelsOut);
  if (render->parsed()) return runRender(ren);
  if (viewCmd->parsed()) return runView(view);
  if (demoCmd->parsed()) return runDemo(demo);
  return 1;
}
