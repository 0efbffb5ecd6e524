// Projection with OpenCV's rational distortion model, checked against cv::projectPoints.
#include <gtest/gtest.h>

#include <glm/trigonometric.hpp>
#include <opencv2/calib3d.hpp>

#include <random>

#include "bsvr/core/CameraIntrinsics.h"

using bsvr::core::CameraIntrinsics;

namespace {
CameraIntrinsics kinectLike() {
  CameraIntrinsics k = CameraIntrinsics::pinhole(640, 480, 517.3, 516.5, 318.6, 255.3);
  k.distortion = {0.2624, -0.9531, -0.0054, 0.0026, 1.1633, 0.05, -0.02, 0.3};
  return k;
}
}  // namespace

TEST(CameraIntrinsics, ProjectMatchesOpenCvRationalModel) {
  const CameraIntrinsics k = kinectLike();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5), z(0.5, 5.0);
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 500; ++i) {
    const double d = z(rng);
    pts.emplace_back(u(rng) * d * 1.1, u(rng) * d * 0.85, d);
  }
  const cv::Mat cameraMatrix = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const auto dist = k.distortion.toOpenCvOrder();
  const cv::Mat distCoeffs(1, 8, CV_64F, const_cast<double*>(dist.data()));
  std::vector<cv::Point2d> expected;
  cv::projectPoints(pts, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cameraMatrix, distCoeffs, expected);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto p = k.project({pts[i].x, pts[i].y, pts[i].z});
    ASSERT_TRUE(p.has_value());
    EXPECT_NEAR(p->x, expected[i].x, 1e-9);
    EXPECT_NEAR(p->y, expected[i].y, 1e-9);
  }
}

TEST(CameraIntrinsics, UnprojectInvertsProject) {
  const CameraIntrinsics k = kinectLike();
  for (int y = 0; y < 480; y += 37)
    for (int x = 0; x < 640; x += 41) {
      const glm::dvec3 pc = k.unproject({x, y}, 2.5);
      EXPECT_DOUBLE_EQ(pc.z, 2.5);
      const auto back = k.project(pc);
      ASSERT_TRUE(back.has_value());
      EXPECT_NEAR(back->x, x, 1e-6);
      EXPECT_NEAR(back->y, y, 1e-6);
    }
}

TEST(CameraIntrinsics, UndistortPixelMatchesOpenCv) {
  const CameraIntrinsics k = kinectLike();
  const cv::Mat cameraMatrix = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const auto dist = k.distortion.toOpenCvOrder();
  const cv::Mat distCoeffs(1, 8, CV_64F, const_cast<double*>(dist.data()));
  // Near the centre OpenCV's iterative undistortion converges; compare there.
  std::vector<cv::Point2d> in{{300, 240}, {350, 200}, {250, 300}, {400, 280}}, out;
  cv::undistortPoints(in, out, cameraMatrix, distCoeffs, cv::noArray(), cameraMatrix,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
  for (std::size_t i = 0; i < in.size(); ++i) {
    const glm::dvec2 u = k.undistortPixel({in[i].x, in[i].y});
    EXPECT_NEAR(u.x, out[i].x, 1e-4);
    EXPECT_NEAR(u.y, out[i].y, 1e-4);
  }
}

TEST(CameraIntrinsics, PointsBehindCameraDoNotProject) {
  const CameraIntrinsics k = kinectLike();
  EXPECT_FALSE(k.project({0.1, 0.1, -1.0}).has_value());
  EXPECT_FALSE(k.project({0.1, 0.1, 0.0}).has_value());
}

TEST(CameraIntrinsics, FovConstructor) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(640, 480, glm::radians(90.0));
  EXPECT_NEAR(k.fx, 320.0, 1e-9);
  const auto edge = k.project({1.0, 0.0, 1.0});
  ASSERT_TRUE(edge.has_value());
  EXPECT_NEAR(edge->x, 319.5 + 320.0, 1e-9);
}
