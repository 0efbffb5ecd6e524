// engine/render's vision-style camera: projectionFromIntrinsics + viewFromCameraPose put world points
// where CameraIntrinsics::project predicts, and readDepth() returns exact metric depth.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>

#include "bsvr/render/PinholeProjection.h"
#include "bsvr/render/Renderer.h"

namespace bsvr::render {
namespace {

// An off-centre principal point, different fx and fy, and a camera pose that is neither axis-aligned
// nor at the origin, so every term of the matrices matters.
const core::CameraIntrinsics kK = core::CameraIntrinsics::pinhole(320, 240, 300.0, 280.0, 171.3, 108.6);
const core::Pose kCamera = core::Pose::fromEulerZYX(0.7, -0.3, 1.9, {1.5, -2.0, 0.8});

core::Mesh quadInCamera(glm::dvec3 centre, glm::dvec3 halfU, glm::dvec3 halfV, glm::vec4 colour) {
  core::Mesh m;
  m.name = "quad";
  const glm::dvec3 c[4] = {centre - halfU - halfV, centre + halfU - halfV, centre + halfU + halfV,
                           centre - halfU + halfV};
  for (const auto& p : c) m.positions.push_back(glm::vec3(kCamera.apply(p)));
  m.indices = {0, 1, 2, 0, 2, 3};
  core::Material mat;
  mat.baseColor = colour;
  mat.doubleSided = true;
  m.materials.push_back(mat);
  m.computeNormals();
  return m;
}

struct GlSetup {
  std::unique_ptr<OffscreenContext> ctx;
  std::unique_ptr<Renderer> renderer;
};
GlSetup makeSetup(int msaa = 0) {
  GlSetup s;
  auto c = OffscreenContext::create(kK.width, kK.height);
  EXPECT_TRUE(c) << c.message();
  s.ctx = std::move(*c);
  RendererOptions o;
  o.msaaSamples = msaa;
  auto r = Renderer::create(*s.ctx, o);
  EXPECT_TRUE(r) << r.message();
  s.renderer = std::move(*r);
  return s;
}

TEST(PinholeProjection, AProjectedPointLandsWhereCameraIntrinsicsPredicts) {
  GlSetup s = makeSetup();
  // Small fronto-parallel squares: their image is an affine copy, so the centroid of the covered
  // pixel centres is the projection of the square's centre.
  const glm::dvec3 centres[] = {{0.31, -0.12, 2.0}, {-0.45, 0.30, 3.1}, {0.02, 0.01, 1.2}};
  for (const auto& centre : centres) {
    auto mesh = quadInCamera(centre, {0.06, 0, 0}, {0, 0.06, 0}, {1, 0, 0, 1});
    auto h = s.renderer->upload(mesh);
    ASSERT_TRUE(h) << h.message();
    s.renderer->beginFrame(viewFromCameraPose(kCamera), projectionFromIntrinsics(kK, 0.1f, 20.0f));
    s.renderer->draw(*h);
    s.renderer->endFrame();
    const core::ImageU8 img = s.renderer->readPixels();
    double su = 0, sv = 0, n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x)
        if (img.at(x, y, 0) > 60) {
          su += x;
          sv += y;
          ++n;
        }
    ASSERT_GT(n, 50);
    const auto expected = kK.project(centre);
    ASSERT_TRUE(expected);
    EXPECT_NEAR(su / n, expected->x, 0.5) << "centre " << centre.x << "," << centre.y << "," << centre.z;
    EXPECT_NEAR(sv / n, expected->y, 0.5) << "centre " << centre.x << "," << centre.y << "," << centre.z;
    s.renderer->release(*h);
  }
}

// Depth of the plane n . X = d (camera frame) seen through pixel (u, v).
double planeDepth(const glm::dvec3& n, double d, double u, double v) {
  const glm::dvec3 ray((u - kK.cx) / kK.fx, (v - kK.cy) / kK.fy, 1.0);
  return d / glm::dot(n, ray);
}

void expectExactPlaneDepth(int msaa, glm::dvec3 normal) {
  GlSetup s = makeSetup(msaa);
  // A large plane through (0, 0, 2.5) with normal n, covering the whole view.
  const glm::dvec3 n = glm::normalize(normal);
  const glm::dvec3 p0(0.0, 0.0, 2.5);
  const glm::dvec3 u = glm::normalize(glm::cross(n, glm::dvec3(0, 1, 0))), v = glm::cross(n, u);
  auto mesh = quadInCamera(p0, 10.0 * u, 10.0 * v, {0.5, 0.5, 0.5, 1});
  auto h = s.renderer->upload(mesh);
  ASSERT_TRUE(h) << h.message();
  s.renderer->beginFrame(viewFromCameraPose(kCamera), projectionFromIntrinsics(kK, 0.1f, 20.0f));
  s.renderer->draw(*h);
  s.renderer->endFrame();
  const core::ImageF depth = s.renderer->readDepth();
  ASSERT_EQ(depth.width, kK.width);
  ASSERT_EQ(depth.height, kK.height);
  double maxErr = 0;
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) maxErr = std::max(maxErr, std::abs(depth.at(x, y) - planeDepth(n, glm::dot(n, p0), x, y)));
  EXPECT_LT(maxErr, 2e-4) << "msaa " << msaa;  // metres, at 2-3 m

  // Nothing drawn: 0.
  s.renderer->beginFrame(viewFromCameraPose(kCamera), projectionFromIntrinsics(kK, 0.1f, 20.0f));
  s.renderer->endFrame();
  const core::ImageF empty = s.renderer->readDepth();
  for (float z : empty.data) ASSERT_EQ(z, 0.0f);
}

TEST(PinholeProjection, ReadDepthIsExactOnAnAnalyticPlane) { expectExactPlaneDepth(0, {0.3, -0.2, 1.0}); }
// With MSAA a sample need not sit at the pixel centre, so only a plane of constant depth is exact.
TEST(PinholeProjection, ReadDepthWithMsaaReadsOneSample) { expectExactPlaneDepth(4, {0.0, 0.0, 1.0}); }

TEST(PinholeProjection, LinearDepthInvertsTheProjection) {
  const glm::mat4 p = projectionFromIntrinsics(kK, 0.1f, 20.0f);
  for (double z : {0.1, 0.5, 3.0, 19.9}) {
    const glm::dvec4 clip = glm::dmat4(p) * glm::dvec4(0.0, 0.0, -z, 1.0);
    const double window = 0.5 * clip.z / clip.w + 0.5;
    EXPECT_NEAR(linearDepth(p, window), z, 1e-5 * z);
  }
  EXPECT_EQ(linearDepth(p, 1.0), 0.0);
}

}  // namespace
}  // namespace bsvr::render
