#include <gtest/gtest.h>

#include <bsvr/render/Camera.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>

using bsvr::render::Camera;

TEST(Camera, TargetProjectsToImageCentre) {
  Camera cam;
  cam.eye = {3, -4, 2};
  cam.target = {0.5f, 0.25f, 0.1f};
  glm::vec3 p;
  ASSERT_TRUE(cam.worldToPixel(cam.target, 320, 240, p));
  EXPECT_NEAR(p.x, 160.0f, 1e-3f);
  EXPECT_NEAR(p.y, 120.0f, 1e-3f);
  EXPECT_GT(p.z, 0.0f);
  EXPECT_LT(p.z, 1.0f);
  // Behind the eye is rejected.
  EXPECT_FALSE(cam.worldToPixel(cam.eye + (cam.eye - cam.target), 320, 240, p));
}

TEST(Camera, ZIsUpInTheImage) {
  Camera cam;
  cam.eye = {0, -5, 0};
  cam.target = {0, 0, 0};
  glm::vec3 high, low, right;
  ASSERT_TRUE(cam.worldToPixel({0, 0, 1}, 200, 100, high));
  ASSERT_TRUE(cam.worldToPixel({0, 0, -1}, 200, 100, low));
  ASSERT_TRUE(cam.worldToPixel({1, 0, 0}, 200, 100, right));
  EXPECT_LT(high.y, 50.0f);  // +z is up: smaller row
  EXPECT_GT(low.y, 50.0f);
  EXPECT_GT(right.x, 100.0f);  // looking along +y, +x is to the right
  // 60 degree vertical field of view: z = tan(30 deg) * 5 lands on the top edge.
  glm::vec3 edge;
  ASSERT_TRUE(cam.worldToPixel({0, 0, 5.0f * std::tan(glm::radians(30.0f))}, 200, 100, edge));
  EXPECT_NEAR(edge.y, 0.0f, 1e-3f);
}

TEST(Camera, LookAtBoxKeepsEveryCornerInView) {
  const glm::vec3 lo(-3, 1, 0), hi(5, 2, 4);
  for (glm::vec3 dir : {glm::vec3(-1, 1.5f, -0.8f), glm::vec3(0, 0, -1), glm::vec3(1, 0, 0)}) {
    const Camera cam = Camera::lookAtBox(lo, hi, dir, 16.0f / 9.0f);
    for (int i = 0; i < 8; ++i) {
      const glm::vec3 c(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
      glm::vec3 p;
      ASSERT_TRUE(cam.worldToPixel(c, 1600, 900, p)) << "corner " << i;
      EXPECT_GE(p.x, 0.0f);
      EXPECT_LE(p.x, 1600.0f);
      EXPECT_GE(p.y, 0.0f);
      EXPECT_LE(p.y, 900.0f);
    }
  }
}

TEST(Camera, TopDownIsOrthographicNorthUp) {
  const glm::vec3 lo(0, 0, 0), hi(20, 10, 3);
  const Camera cam = Camera::topDown(lo, hi, 2.0f);
  EXPECT_TRUE(cam.orthographic);
  glm::vec3 sw, ne, swTop;
  ASSERT_TRUE(cam.worldToPixel({0, 0, 0}, 400, 200, sw));
  ASSERT_TRUE(cam.worldToPixel({20, 10, 0}, 400, 200, ne));
  ASSERT_TRUE(cam.worldToPixel({0, 0, 3}, 400, 200, swTop));
  EXPECT_LT(ne.y, sw.y);  // north (+y) is up in the image
  EXPECT_GT(ne.x, sw.x);  // east (+x) to the right
  EXPECT_NEAR(sw.x, swTop.x, 1e-3f);  // orthographic: height does not move a point
  EXPECT_GE(sw.x, 0.0f);
  EXPECT_LE(ne.x, 400.0f);
  EXPECT_GT(ne.x - sw.x, 0.9f * 400.0f);  // the box fills the frame (5% margin)
}
