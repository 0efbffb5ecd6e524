#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/Image.h"
#include "bsvr/io/Tum.h"

using namespace bsvr;

TEST(Tum, ListRoundTrip) {
  const auto dir = test::scratchDir();
  const std::vector<io::TumEntry> entries = {{1305031229.528784, "rgb/1305031229.528784.png"},
                                             {1305031229.628790, "rgb/with space.png"}};
  ASSERT_TRUE(io::writeTumList(dir / "rgb.txt", entries, "color images\nfile: x").ok());
  const auto text = test::readText(dir / "rgb.txt");
  EXPECT_EQ(text.rfind("# color images\n# file: x\n1305031229.528784 rgb/", 0), 0u) << text;
  auto back = io::readTumList(dir / "rgb.txt");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ((*back)[i].timestamp, entries[i].timestamp);
    EXPECT_EQ((*back)[i].value, entries[i].value);
  }
}

TEST(Tum, TrajectoryRoundTrip) {
  const auto dir = test::scratchDir();
  std::vector<io::TumPose> poses;
  for (int i = 0; i < 20; ++i)
    poses.push_back({1305031229.5 + i * 0.01,
                     core::Pose::fromEulerZYX(0.1 * i, -0.05 * i, 0.02 * i, {i * 0.3, -1.25, 1e-4 * i})});
  ASSERT_TRUE(io::writeTumTrajectory(dir / "gt.txt", poses).ok());
  auto back = io::readTumTrajectory(dir / "gt.txt");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR((*back)[i].timestamp, poses[i].timestamp, 1e-6);
    EXPECT_LT(core::Pose::translationDistance((*back)[i].pose, poses[i].pose), 1e-12);
    EXPECT_LT(core::Pose::rotationAngle((*back)[i].pose, poses[i].pose), 1e-7);
  }
}

TEST(Tum, AssociateIsGreedyByDifference) {
  // a[1] and a[2] both want b[1]; the closer pair (a[2], b[1]) wins and a[1] takes b[0]... if in
  // range. Brute-force reimplementation of associate.py over all pairs checks the result.
  const std::vector<double> a = {0.000, 0.100, 0.112, 0.300, 0.5};
  const std::vector<double> b = {0.085, 0.110, 0.295, 0.290, 0.9};
  const auto m = io::associate(a, b, 0.02);
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {{1, 0}, {2, 1}, {3, 2}};
  EXPECT_EQ(m, expected);
  // Offset shifts b.
  const auto shifted = io::associate({1.0, 2.0}, {0.5, 1.5}, 0.02, 0.5);
  EXPECT_EQ(shifted, (std::vector<std::pair<std::size_t, std::size_t>>{{0, 0}, {1, 1}}));
  EXPECT_TRUE(io::associate({1.0}, {1.02}, 0.02).empty());  // strictly less than max difference
  // Sorted by the first timestamp even when a is unsorted.
  const auto unsorted = io::associate({2.0, 1.0}, {1.001, 2.001}, 0.02);
  EXPECT_EQ(unsorted, (std::vector<std::pair<std::size_t, std::size_t>>{{1, 0}, {0, 1}}));
}

TEST(Tum, Freiburg1RpySequence) {
  BSVR_REQUIRE_EXTERNAL("tum/rgbd_dataset_freiburg1_rpy/rgb.txt");
  const auto dir = test::externalDataDir() / "tum/rgbd_dataset_freiburg1_rpy";
  auto rgb = io::readTumList(dir / "rgb.txt");
  auto depth = io::readTumList(dir / "depth.txt");
  auto gt = io::readTumTrajectory(dir / "groundtruth.txt");
  ASSERT_TRUE(rgb.ok()) << rgb.message();
  ASSERT_TRUE(depth.ok()) << depth.message();
  ASSERT_TRUE(gt.ok()) << gt.message();
  EXPECT_EQ(rgb->size(), 50u);
  EXPECT_EQ(depth->size(), 50u);
  EXPECT_EQ(gt->size(), 492u);
  for (const auto& p : *gt) EXPECT_NEAR(glm::length(p.pose.rotation()), 1.0, 1e-9);

  std::vector<double> ta, tb;
  for (const auto& e : *rgb) ta.push_back(e.timestamp);
  for (const auto& e : *depth) tb.push_back(e.timestamp);
  const auto pairs = io::associate(ta, tb);
  ASSERT_EQ(pairs.size(), 50u);
  // associations.txt: "t_rgb rgb/file t_depth depth/file".
  std::istringstream assoc(test::readText(dir / "associations.txt"));
  std::string line;
  std::size_t k = 0;
  while (std::getline(assoc, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double t1, t2;
    std::string f1, f2;
    ASSERT_TRUE(ls >> t1 >> f1 >> t2 >> f2) << line;
    ASSERT_LT(k, pairs.size());
    EXPECT_NEAR(ta[pairs[k].first], t1, 1e-6) << line;
    EXPECT_EQ((*rgb)[pairs[k].first].value, f1);
    EXPECT_NEAR(tb[pairs[k].second], t2, 1e-6) << line;
    EXPECT_EQ((*depth)[pairs[k].second].value, f2);
    ++k;
  }
  EXPECT_EQ(k, 50u);

  auto seq = io::readTumSequence(dir);
  ASSERT_TRUE(seq.ok()) << seq.message();
  ASSERT_EQ(seq->frames.size(), 50u);
  EXPECT_EQ(seq->groundTruth.size(), 492u);
  EXPECT_TRUE(std::filesystem::exists(seq->frames[0].depth));
  auto d = io::readDepthPng(seq->frames[0].depth);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->raw.width, 640);
  EXPECT_EQ(d->raw.height, 480);
  const auto metres = d->toMetres();
  std::vector<float> valid;
  for (float v : metres.data)
    if (v > 0) valid.push_back(v);
  ASSERT_GT(valid.size(), metres.data.size() / 2);
  std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
  const float median = valid[valid.size() / 2];
  EXPECT_GT(median, 0.4f);  // an office desk scene seen by a Kinect: about 1 m
  EXPECT_LT(median, 4.0f);
  auto colour = io::readImage(seq->frames[0].rgb);
  ASSERT_TRUE(colour.ok()) << colour.message();
  EXPECT_EQ(colour->channels, 3);
}

TEST(Tum, BadInputs) {
  const auto dir = test::scratchDir();
  std::filesystem::create_directories(dir / "rgb");
  std::filesystem::create_directories(dir / "depth");
  test::writeText(dir / "rgb/1.0.png", "x");
  test::writeText(dir / "depth/1.0.png", "x");
  test::writeText(dir / "rgb.txt", "# color images\n# timestamp filename\n1.0 rgb/1.0.png\n\n2.0 rgb/2.0.png\n");
  test::writeText(dir / "depth.txt", "1.0 depth/1.0.png\n");
  auto r = io::readTumSequence(dir);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("rgb.txt: line 5"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("rgb/2.0.png' not found"), std::string::npos) << r.message();

  test::writeText(dir / "bad.txt", "# x\n1.0 a.png\nabc b.png\n");
  auto l = io::readTumList(dir / "bad.txt");
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.message().find("bad.txt: line 3: timestamp 'abc'"), std::string::npos) << l.message();

  test::writeText(dir / "gt.txt", "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  auto g = io::readTumTrajectory(dir / "gt.txt");
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.message().find("gt.txt: line 2"), std::string::npos) << g.message();
  test::writeText(dir / "gt.txt", "1.0 0 0 0 0 0 0 0\n");
  EXPECT_FALSE(io::readTumTrajectory(dir / "gt.txt").ok());
  auto missing = io::readTumSequence(dir / "nowhere");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("rgb.txt"), std::string::npos);
}
