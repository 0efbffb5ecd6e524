#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "FlyCamera.h"

using bsvr::app::FlyCamera;
using bsvr::app::FlyInput;

TEST(FlyCamera, StartsLookingWhereTheCameraLooked) {
  bsvr::render::Camera c;
  c.eye = {0, 0, 1.6f};
  c.target = {1, 1, 1.6f};
  FlyCamera fly(c);
  EXPECT_NEAR(fly.yaw(), 0.7853981, 1e-6);
  EXPECT_NEAR(fly.pitch(), 0.0, 1e-6);
}

TEST(FlyCamera, MovesAtItsSpeedInTheViewDirection) {
  bsvr::render::Camera c;
  c.eye = {0, 0, 1.6f};
  c.target = {1, 0, 1.6f};
  FlyCamera fly(c);
  fly.setSpeed(2.0);
  FlyInput in;
  in.forward = true;
  fly.update(in, 0.5);
  EXPECT_NEAR(fly.camera().eye.x, 1.0f, 1e-5f);
  in = {};
  in.right = true;  // looking along +x, right is -y
  fly.update(in, 0.5);
  EXPECT_NEAR(fly.camera().eye.y, -1.0f, 1e-5f);
  in = {};
  in.up = true;
  in.fast = true;
  fly.update(in, 0.25);
  EXPECT_NEAR(fly.camera().eye.z, 1.6f + 2.0f, 1e-5f);
}

TEST(FlyCamera, MouseTurnsAndPitchIsClamped) {
  bsvr::render::Camera c;
  c.eye = {0, 0, 0};
  c.target = {1, 0, 0};
  FlyCamera fly(c);
  FlyInput in;
  in.mouseDy = -100000;  // far past straight up
  fly.update(in, 0.0);
  EXPECT_LT(fly.pitch(), 1.5708);
  EXPECT_GT(fly.pitch(), 1.5);
  const glm::vec3 f = glm::normalize(fly.camera().target - fly.camera().eye);
  EXPECT_GT(f.z, 0.99f);
}
