#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "IoTestUtil.h"
#include "TestSupport.h"
#include "bsvr/io/Image.h"

using namespace bsvr;

namespace {
core::ImageU8 pattern(int w, int h, int c) {
  core::ImageU8 img(w, h, c);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int k = 0; k < c; ++k) img.at(x, y, k) = static_cast<std::uint8_t>((x * 37 + y * 11 + k * 70) % 256);
  return img;
}
}  // namespace

TEST(Image, PngRoundTripGreyRgbRgba) {
  const auto dir = test::scratchDir();
  for (int c : {1, 3, 4}) {
    const auto img = pattern(17, 9, c);
    const auto path = dir / ("img" + std::to_string(c) + ".png");
    ASSERT_TRUE(io::writePng(img, path).ok());
    auto back = io::readImage(path);
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_EQ(back->channels, c);
    EXPECT_EQ(*back, img);
  }
  EXPECT_EQ(test::listDir(dir), (std::vector<std::string>{"img1.png", "img3.png", "img4.png"}));
}

TEST(Image, ChannelOrderIsRgbOnDisk) {
  // OpenCV itself reads the file back in BGR: a red pixel must be stored as red.
  const auto dir = test::scratchDir();
  core::ImageU8 img(2, 1, 3);
  img.at(0, 0, 0) = 255;  // red
  img.at(1, 0, 2) = 255;  // blue
  ASSERT_TRUE(io::writePng(img, dir / "rb.png").ok());
  const cv::Mat m = cv::imread((dir / "rb.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(m.empty());
  EXPECT_EQ(m.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(m.at<cv::Vec3b>(0, 1), cv::Vec3b(255, 0, 0));
  // And a JPEG written by OpenCV comes back as RGB, approximately.
  cv::Mat green(8, 8, CV_8UC3, cv::Scalar(0, 200, 0));
  ASSERT_TRUE(cv::imwrite((dir / "g.jpg").string(), green));
  auto jpg = io::readImage(dir / "g.jpg");
  ASSERT_TRUE(jpg.ok()) << jpg.message();
  EXPECT_EQ(jpg->channels, 3);
  EXPECT_NEAR(jpg->at(4, 4, 1), 200, 4);
  EXPECT_LT(jpg->at(4, 4, 0), 8);
  EXPECT_LT(jpg->at(4, 4, 2), 8);
}

TEST(Image, EncodeDecodeInMemory) {
  const auto img = pattern(5, 4, 4);
  auto bytes = io::encodePng(img);
  ASSERT_TRUE(bytes.ok()) << bytes.message();
  ASSERT_GT(bytes->size(), 8u);
  EXPECT_EQ((*bytes)[1], 'P');
  auto back = io::decodeImage(*bytes, "mem");
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(*back, img);
  auto bad = io::decodeImage({1, 2, 3, 4, 5}, "chair.glb: texture image 2");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("chair.glb: texture image 2"), std::string::npos) << bad.message();
  EXPECT_FALSE(io::encodePng(core::ImageU8{}).ok());
}

TEST(Image, DepthPng16RoundTrip) {
  const auto dir = test::scratchDir();
  core::DepthImage16 d;
  d.raw = core::ImageU16(31, 7, 1);
  for (std::size_t i = 0; i < d.raw.data.size(); ++i) d.raw.data[i] = static_cast<std::uint16_t>(i * 2113 % 65536);
  ASSERT_TRUE(io::writeDepthPng(d, dir / "d.png").ok());
  auto back = io::readDepthPng(dir / "d.png", 1000.0);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->raw, d.raw);
  EXPECT_EQ(back->unitsPerMetre, 1000.0);
  // Independent check: OpenCV sees a 16-bit single-channel file.
  const cv::Mat m = cv::imread((dir / "d.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(m.type(), CV_16UC1);
  EXPECT_EQ(m.at<std::uint16_t>(1, 2), d.raw.at(2, 1));
}

TEST(Image, DepthRejectsEightBit) {
  const auto dir = test::scratchDir();
  ASSERT_TRUE(io::writePng(pattern(4, 4, 3), dir / "colour.png").ok());
  auto r = io::readDepthPng(dir / "colour.png");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("colour.png"), std::string::npos);
  EXPECT_NE(r.message().find("16-bit single-channel"), std::string::npos) << r.message();
}

TEST(Image, UnreadablePathsGiveClearErrors) {
  const auto dir = test::scratchDir();
  auto missing = io::readImage(dir / "nope.png");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("io::readImage()"), std::string::npos);
  EXPECT_NE(missing.message().find("nope.png: file not found"), std::string::npos) << missing.message();
  test::writeText(dir / "garbage.png", "this is not a png");
  auto garbage = io::readImage(dir / "garbage.png");
  ASSERT_FALSE(garbage.ok());
  EXPECT_NE(garbage.message().find("garbage.png"), std::string::npos);
  EXPECT_NE(garbage.message().find("decode"), std::string::npos) << garbage.message();
  auto isDir = io::readImage(dir);
  ASSERT_FALSE(isDir.ok());
  EXPECT_NE(isDir.message().find("directory"), std::string::npos);
}

TEST(Image, FailedWriteLeavesNothing) {
  const auto dir = test::scratchDir();
  EXPECT_FALSE(io::writePng(pattern(3, 3, 3), dir / "missing-folder" / "x.png").ok());
  core::ImageU8 twoChannels(3, 3, 2);
  EXPECT_FALSE(io::writePng(twoChannels, dir / "two.png").ok());
  EXPECT_TRUE(test::listDir(dir).empty());
}
