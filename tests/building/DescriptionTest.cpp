// Parsing and validation of building.json: the sample parses, and bad descriptions fail with
// messages that name the file, the field and what is wrong.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "TestSupport.h"
#include "bsvr/building/Description.h"

namespace bsvr::building {
namespace {

std::filesystem::path sampleDir() { return test::sourceDir() / "assets/buildings/office"; }

std::string minimal(const std::string& walls, const std::string& extra = "") {
  return R"({"version": 1, "walls": [)" + walls + "]" + extra + "}";
}

std::string errorOf(const std::string& text) {
  auto r = parseDescription(text, "test.json");
  EXPECT_FALSE(r.ok()) << "expected an error for: " << text;
  return r.ok() ? std::string() : r.message();
}

TEST(BuildingDescription, SampleParses) {
  auto r = readDescription(sampleDir());
  ASSERT_TRUE(r.ok()) << r.message();
  const Description& d = *r;
  EXPECT_EQ(d.version, 1);
  EXPECT_EQ(d.name, "office");
  EXPECT_EQ(d.walls.size(), 13u);
  EXPECT_EQ(d.rooms.size(), 9u);
  EXPECT_EQ(d.spots.size(), 14u);
  EXPECT_GE(d.decorations.size(), 15u);
  EXPECT_DOUBLE_EQ(d.wallHeight, 2.6);
  EXPECT_DOUBLE_EQ(d.markerSize, 0.2);
  int exits = 0;
  for (const WallSpec& w : d.walls)
    for (const DoorSpec& door : w.doors) exits += door.exit ? 1 : 0;
  EXPECT_EQ(exits, 2);
  // Footprint within the 15-25 m x 10-15 m the drills are designed for.
  double maxX = 0, maxY = 0;
  for (const WallSpec& w : d.walls) {
    maxX = std::max({maxX, w.from.x, w.to.x});
    maxY = std::max({maxY, w.from.y, w.to.y});
  }
  EXPECT_GE(maxX, 15.0);
  EXPECT_LE(maxX, 25.0);
  EXPECT_GE(maxY, 10.0);
  EXPECT_LE(maxY, 15.0);
  // The same file read directly gives the same description.
  auto direct = readDescription(sampleDir() / "building.json");
  ASSERT_TRUE(direct.ok()) << direct.message();
  EXPECT_EQ(toJson(*direct), toJson(d));
}

TEST(BuildingDescription, NormalisedJsonRoundTrips) {
  auto r = readDescription(sampleDir());
  ASSERT_TRUE(r.ok()) << r.message();
  const std::string text = toJson(*r);
  auto again = parseDescription(text, "normalised.json");
  ASSERT_TRUE(again.ok()) << again.message();
  EXPECT_EQ(toJson(*again), text);
  EXPECT_EQ(again->spots.size(), r->spots.size());
  EXPECT_EQ(again->walls[1].doors[0].name, "exit-east");
}

TEST(BuildingDescription, MissingFieldIsNamed) {
  const std::string msg = errorOf(minimal(R"({"name": "a", "from": [0, 0]})"));
  EXPECT_NE(msg.find("building::parseDescription(): test.json: walls[0]: missing field 'to'"), std::string::npos) << msg;
  EXPECT_NE(errorOf(R"({"walls": []})").find("missing field 'version'"), std::string::npos);
}

TEST(BuildingDescription, ZeroDoorWidthIsNamed) {
  const std::string msg =
      errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": [5, 0], "doors": [{"offset": 2, "width": 0.0}]})"));
  EXPECT_NE(msg.find("walls[0].doors[0]: width 0.0 must be positive"), std::string::npos) << msg;
}

TEST(BuildingDescription, DoorWiderThanItsWall) {
  const std::string msg =
      errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": [2, 0], "doors": [{"offset": 1, "width": 3}]})"));
  EXPECT_NE(msg.find("walls[0].doors[0]: does not fit in its wall 'a'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[-0.5, 2.5]"), std::string::npos) << msg;
}

TEST(BuildingDescription, OverlappingDoorsAndJunctions) {
  std::string msg = errorOf(minimal(
      R"({"name": "a", "from": [0, 0], "to": [6, 0], "doors": [{"offset": 2, "width": 1}, {"offset": 2.8, "width": 1}]})"));
  EXPECT_NE(msg.find("walls[0].doors[1]: the opening [2.3, 3.3] m overlaps doors[0]"), std::string::npos) << msg;
  // A wall joining at x = 3 leaves no room for a door centred there.
  msg = errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": [6, 0], "doors": [{"offset": 3, "width": 1}]},
                           {"name": "b", "from": [3, 0], "to": [3, 4]})"));
  EXPECT_NE(msg.find("walls[0].doors[0]: the opening [2.5, 3.5] m overlaps the wall 'b'"), std::string::npos) << msg;
}

TEST(BuildingDescription, DuplicateMarkerId) {
  const std::string msg = errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": [6, 0]})",
                                          R"(, "furniture": [{"id": 3, "kind": "chair", "position": [1, 1]},
                                                             {"id": 3, "kind": "table", "position": [3, 1]}])"));
  EXPECT_NE(msg.find("furniture[1].id: marker id 3 is used twice (also furniture[0])"), std::string::npos) << msg;
}

TEST(BuildingDescription, OtherFieldErrors) {
  const std::string wall = R"({"name": "a", "from": [0, 0], "to": [6, 0]})";
  EXPECT_NE(errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": [6, 0], "widht": 1})"))
                .find("walls[0]: unknown field 'widht'"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall + "," + wall)).find("walls[1].name: 'a' is used twice"), std::string::npos);
  EXPECT_NE(errorOf(minimal(R"({"name": "a", "from": [0, 0], "to": "east"})")).find("walls[0].to: must be an array"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "furniture": [{"id": 50, "kind": "chair", "position": [1, 1]}])"))
                .find("furniture[0].id: 50 is outside DICT_4X4_50"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "furniture": [{"id": 1, "kind": "sofa", "position": [1, 1]}])"))
                .find("furniture[0].kind: 'sofa' is not one of: chair, table"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "furniture": [{"id": 1, "kind": "chair", "position": [1, 0.05]}])"))
                .find("overlaps wall 'a'"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "decorations": [{"wall": "b", "side": "left", "offset": 1}])"))
                .find("decorations[0].wall: no wall is named 'b'"),
            std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "decorations": [{"wall": "a", "side": "left", "offset": 5.8}])"))
                .find("decorations[0]: does not fit on wall 'a'"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"version": 2, "walls": []})").find("version: 2 is not supported"), std::string::npos);
  EXPECT_NE(errorOf(minimal(wall, R"(, "rooms": [{"name": "r", "min": [2, 2], "max": [1, 3]}])")).find("rooms[0]: max"),
            std::string::npos);
}

TEST(BuildingDescription, MalformedJsonGivesLineAndColumn) {
  const std::string msg = errorOf("{\n  \"version\": 1,\n  \"walls\": [ }\n");
  EXPECT_NE(msg.find("test.json: malformed JSON"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3, column 14"), std::string::npos) << msg;
}

TEST(BuildingDescription, ReadErrorsNameTheFile) {
  const auto dir = test::scratchDir();
  auto missing = readDescription(dir / "nope.json");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("cannot open"), std::string::npos);
  {
    std::ofstream f(dir / "building.json");
    f << minimal(R"({"name": "a", "from": [0, 0], "to": [5, 0], "doors": [{"offset": 2, "width": 0.0}]})");
  }
  auto bad = readDescription(dir);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message().rfind("building::readDescription(): building.json: walls[0].doors[0]: width 0.0 must be positive", 0),
            0u)
      << bad.message();
}

}  // namespace
}  // namespace bsvr::building
