#include "bsvr/building/FurnitureModels.h"

#include <fmt/format.h>

#include <system_error>

#include "MeshBuilder.h"
#include "bsvr/io/Gltf.h"

namespace bsvr::building {
namespace {

core::Material coloured(const char* name, const glm::vec4& colour, float roughness, float metallic = 0.0f) {
  core::Material m;
  m.name = name;
  m.baseColor = colour;
  m.roughness = roughness;
  m.metallic = metallic;
  return m;
}

void legs(core::Mesh& mesh, double halfX, double halfY, double size, double z0, double z1) {
  for (int sx : {-1, 1})
    for (int sy : {-1, 1}) {
      const double cx = sx * (halfX - size / 2), cy = sy * (halfY - size / 2);
      addBox(mesh, {cx - size / 2, cy - size / 2, z0}, {cx + size / 2, cy + size / 2, z1});
    }
}

}  // namespace

core::Model makeChair(const ModelOptions& o) {
  core::Mesh mesh;
  mesh.name = "chair";
  mesh.materials.push_back(coloured("chair_frame", o.woodColor, 0.6f));
  mesh.materials.push_back(coloured("chair_fabric", o.fabricColor, 0.95f));
  const double hx = o.seatDepth / 2, hy = o.seatWidth / 2, leg = o.chairLegSize;
  const double seatBottom = o.seatHeight - o.seatThickness, backTop = o.seatHeight + o.backHeight;

  beginSubmesh(mesh, 0);
  legs(mesh, hx, hy, leg, 0.0, seatBottom);
  // The rear legs continue as the back posts (the back is at -x: the sitter faces +x).
  for (int sy : {-1, 1}) {
    const double cy = sy * (hy - leg / 2);
    addBox(mesh, {-hx, cy - leg / 2, o.seatHeight}, {-hx + leg, cy + leg / 2, backTop});
  }
  beginSubmesh(mesh, 1);
  addBox(mesh, {-hx, -hy, seatBottom}, {hx, hy, o.seatHeight});
  // Back rest between the posts, upper part of the back.
  const double restBottom = o.seatHeight + o.backHeight * 0.35;
  addBox(mesh, {-hx, -hy + leg, restBottom}, {-hx + o.backThickness, hy - leg, backTop - 0.01});
  finishSubmeshes(mesh);

  core::Model model;
  model.addMeshNode(std::move(mesh), "chair", glm::mat4(1.0f),
                    fmt::format(R"({{"kind":"chair","seat_height":{},"forward":"+x"}})", o.seatHeight));
  return model;
}

core::Model makeTable(const ModelOptions& o) {
  core::Mesh mesh;
  mesh.name = "table";
  mesh.materials.push_back(coloured("table_top", o.woodColor, 0.5f));
  mesh.materials.push_back(coloured("table_legs", o.metalColor, 0.35f, 0.8f));
  const double hx = o.tableLength / 2, hy = o.tableWidth / 2, topBottom = o.tableHeight - o.topThickness;
  beginSubmesh(mesh, 0);
  addBox(mesh, {-hx, -hy, topBottom}, {hx, hy, o.tableHeight});
  beginSubmesh(mesh, 1);
  legs(mesh, hx - o.legInset, hy - o.legInset, o.tableLegSize, 0.0, topBottom);
  finishSubmeshes(mesh);

  core::Model model;
  model.addMeshNode(std::move(mesh), "table", glm::mat4(1.0f),
                    fmt::format(R"({{"kind":"table","height":{},"forward":"+x"}})", o.tableHeight));
  return model;
}

core::Status writeSampleModels(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return core::fail("building::writeSampleModels(): {}: cannot create the folder: {}", dir.string(), ec.message());
  if (core::Status s = io::writeGltf(makeChair(), dir / "chair.glb"); !s) return s;
  return io::writeGltf(makeTable(), dir / "table.glb");
}

}  // namespace bsvr::building
