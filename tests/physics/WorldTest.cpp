// physics::World basics: mass properties, errors, sleeping, determinism and the fixed step,
// breakable joints, setMass, and collision shapes from the sample office's concave furniture.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <cstring>
#include <iostream>
#include <numbers>

#include "Motions.h"
#include "TestSupport.h"
#include "bsvr/io/Gltf.h"
#include "bsvr/physics/World.h"

namespace bsvr::physics {
namespace {

constexpr double g = 9.81;
const glm::dquat kIdentity(1, 0, 0, 0);

std::unique_ptr<World> makeWorld(WorldOptions o = {}) {
  auto w = createWorld(o);
  EXPECT_TRUE(w.ok());
  return std::move(w).value();
}

BodyDesc boxDesc(const std::string& name, const glm::dvec3& half, const glm::dvec3& base, double mass = 10.0) {
  BodyDesc d;
  d.name = name;
  d.shape = Shape::box(half, core::Pose(kIdentity, {0, 0, half.z}));
  d.mass = mass;
  d.friction = 0.6;
  d.pose = core::Pose(kIdentity, base);
  return d;
}

std::vector<glm::dvec3> cubePoints(double half, const glm::dvec3& c) {
  std::vector<glm::dvec3> p;
  for (int i = 0; i < 8; ++i) p.push_back(c + half * glm::dvec3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1));
  return p;
}

TEST(World, MassPropertiesFromGeometry) {
  // Exact closed forms: box 8abc, cylinder pi r^2 2hh, hull of a cube = the cube; the compound's
  // centre of mass is the volume-weighted mean of the parts' centres.
  auto box = massProperties(Shape::box({0.5, 1.0, 1.5}, core::Pose(kIdentity, {0, 0, 1.5})));
  ASSERT_TRUE(box.ok());
  EXPECT_NEAR(box->volume, 6.0, 1e-12);
  EXPECT_NEAR(box->centerOfMass.z, 1.5, 1e-12);
  auto cyl = massProperties(Shape::cylinder(0.2, 0.5));
  ASSERT_TRUE(cyl.ok());
  EXPECT_NEAR(cyl->volume, std::numbers::pi * 0.04, 1e-12);
  auto hull = massProperties(Shape::convexHull(cubePoints(0.5, {1, 2, 3})));
  ASSERT_TRUE(hull.ok()) << hull.message();
  EXPECT_NEAR(hull->volume, 1.0, 1e-9);
  EXPECT_NEAR(glm::length(hull->centerOfMass - glm::dvec3(1, 2, 3)), 0.0, 1e-9);
  Shape two = Shape::convexHull(cubePoints(0.5, {0, 0, 0.5}));
  two.parts.push_back(Shape::box({1.0, 0.5, 0.5}, core::Pose(kIdentity, {3, 0, 0.5})).parts[0]);  // volume 2
  auto m = massProperties(two);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->volume, 3.0, 1e-9);
  EXPECT_NEAR(m->centerOfMass.x, 2.0, 1e-9);  // (1*0 + 2*3) / 3
}

TEST(World, OffCentreMassKeepsBodyFrameAndTopplesAboutTheTrueCentre) {
  // An L made of a post and an arm: the centre of mass lies outside the post's footprint, so the
  // body must tip over towards the arm; its pose stays the body (model) frame given at addBody.
  auto w = makeWorld();
  w->addGroundPlane(0.0, 1.0, 0.0);
  BodyDesc d;
  d.name = "L";
  d.mass = 5.0;
  d.shape = Shape::box({0.05, 0.05, 0.5}, core::Pose(kIdentity, {0, 0, 0.5}));
  d.shape.parts.push_back(Shape::box({0.4, 0.05, 0.05}, core::Pose(kIdentity, {0.45, 0, 0.95})).parts[0]);
  d.pose = core::Pose(kIdentity, {2, 0, 0});
  auto id = w->addBody(d);
  ASSERT_TRUE(id.ok()) << id.message();
  EXPECT_LT(core::Pose::translationDistance(w->pose(*id), d.pose), 1e-12);
  EXPECT_GT(w->centerOfMass(*id).x, 2.05);  // outside the post
  w->step(3.0);
  const glm::dvec3 up = w->pose(*id).rotate({0, 0, 1});
  EXPECT_GT(up.x, 0.5);  // fell towards +x, the arm's side
}

TEST(World, BadInputIsAnErrorNamingTheBody) {
  auto w = makeWorld();
  auto zero = w->addBody(boxDesc("crate-7", {0.1, 0.1, 0.1}, {0, 0, 0}, 0.0));
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.message().find("crate-7"), std::string::npos) << zero.message();
  EXPECT_NE(zero.message().find("mass"), std::string::npos);
  EXPECT_FALSE(w->addBody(boxDesc("neg", {0.1, 0.1, 0.1}, {0, 0, 0}, -2.0)).ok());
  EXPECT_FALSE(w->addBody(boxDesc("nan", {0.1, 0.1, 0.1}, {0, 0, 0}, std::nan(""))).ok());
  auto flatBox = w->addBody(boxDesc("flat", {0.1, 0.0, 0.1}, {0, 0, 0}));
  ASSERT_FALSE(flatBox.ok());
  EXPECT_NE(flatBox.message().find("flat"), std::string::npos);
  EXPECT_EQ(w->bodyCount(), 0u);

  const BodyId ok = *w->addBody(boxDesc("ok", {0.1, 0.1, 0.1}, {0, 0, 0}));
  auto setZero = w->setMass(ok, 0.0);
  ASSERT_FALSE(setZero.ok());
  EXPECT_NE(setZero.message().find("'ok'"), std::string::npos);
  EXPECT_FALSE(w->addFixedJoint(ok, ok, {0, 0, 0}, 1.0).ok());

  WorldOptions bad;
  bad.fixedStep = 0.0;
  EXPECT_FALSE(createWorld(bad).ok());

  core::Mesh empty;
  empty.name = "nothing";
  EXPECT_FALSE(shapeFromMesh(empty).ok());
  EXPECT_FALSE(w->addStaticMesh(empty, 0.5, 0.0).ok());
  core::Mesh quad;  // all vertices in one plane: no volume
  quad.name = "quad";
  quad.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  auto flat = shapeFromMesh(quad);
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.message().find("quad"), std::string::npos) << flat.message();
  ShapeFromMeshOptions dec;
  dec.method = ShapeFromMeshOptions::Method::Decomposition;
  EXPECT_FALSE(shapeFromMesh(quad, dec).ok());
  quad.indices = {0, 1, 7};
  EXPECT_FALSE(shapeFromMesh(quad).ok());
}

TEST(World, FallsRestsAndSleepsThenGroundMotionWakesIt) {
  // Free fall: z(t) = z0 - g t^2 / 2 before contact (exact up to the integrator's O(h) offset:
  // symplectic Euler gives z0 - g h^2 n(n+1)/2).
  auto w = makeWorld();
  w->addGroundPlane(0.0, 1.0, 0.0);
  const BodyId b = *w->addBody(boxDesc("box", {0.2, 0.2, 0.2}, {0, 0, 2.0}));
  w->step(0.25);
  const double h = w->options().fixedStep;
  const double n = double(w->stepCount());
  EXPECT_NEAR(w->pose(b).translation().z, 2.0 - g * h * h * n * (n + 1) / 2.0, 1e-9);
  w->step(4.0);
  EXPECT_NEAR(w->pose(b).translation().z, 0.0, 2e-3);  // resting on the floor (contact slop)
  EXPECT_TRUE(w->sleeping(b));
  w->setGroundMotion(test::SineMotion{0.1 * g, 2.0, w->time(), 2.0});
  w->step(0.2);
  EXPECT_FALSE(w->sleeping(b));
}

struct Snapshot {
  std::vector<core::Pose> poses;
};
Snapshot runScene(bool oneBigStep) {
  auto w = makeWorld();
  w->addGroundPlane(0.0, 1.0, 0.0);
  std::vector<BodyId> ids;
  for (int i = 0; i < 12; ++i) {
    BodyDesc d = boxDesc("b" + std::to_string(i), {0.1 + 0.02 * i, 0.15, 0.1}, {0.05 * i, 0.0, 0.25 * i});
    if (i % 3 == 1) d.shape = Shape::convexHull(cubePoints(0.12, {0, 0, 0.12}));
    if (i % 3 == 2) d.shape = Shape::cylinder(0.1, 0.15, core::Pose(kIdentity, {0, 0, 0.15}));
    d.pose = core::Pose(glm::angleAxis(0.3 * i, glm::normalize(glm::dvec3(1, 2, 3))), d.pose.translation());
    ids.push_back(*w->addBody(d));
  }
  w->setGroundMotion(test::SineMotion{0.4 * g, 1.5, 0.2, 3.0});
  if (oneBigStep) {
    w->step(1.0);
  } else {
    for (int i = 0; i < 10; ++i) w->step(0.1);
  }
  EXPECT_EQ(w->stepCount(), 240);
  Snapshot s;
  for (BodyId id : ids) s.poses.push_back(w->pose(id));
  return s;
}

bool bitIdentical(const core::Pose& a, const core::Pose& b) {
  return std::memcmp(&a.translation(), &b.translation(), sizeof(glm::dvec3)) == 0 &&
         std::memcmp(&a.rotation(), &b.rotation(), sizeof(glm::dquat)) == 0;
}

TEST(World, DeterministicAndIndependentOfCallerStep) {
  const Snapshot a = runScene(false), b = runScene(false), c = runScene(true);
  ASSERT_EQ(a.poses.size(), c.poses.size());
  double moved = 0.0;
  for (std::size_t i = 0; i < a.poses.size(); ++i) {
    EXPECT_TRUE(bitIdentical(a.poses[i], b.poses[i])) << "body " << i;
    EXPECT_TRUE(bitIdentical(a.poses[i], c.poses[i])) << "body " << i;
    moved += glm::length(a.poses[i].translation());
  }
  EXPECT_GT(moved, 1.0);  // a non-trivial scene
  // A partial step does not advance the clock; the remainder carries over.
  auto w = makeWorld();
  EXPECT_EQ(w->step(0.5 / 240.0), 0);
  EXPECT_EQ(w->step(0.5 / 240.0), 1);
  EXPECT_DOUBLE_EQ(w->time(), 1.0 / 240.0);
}

TEST(World, FixedJointBreaksAboveItsThresholdOnly) {
  // A 10 kg block hangs from the ground by a weld at its centre of mass: the joint carries m g, an
  // impulse of m g h per step (h = 1/240 s). A threshold of 1.5 m g h holds; 0.7 m g h breaks at once.
  const double m = 10.0, h = 1.0 / 240.0, load = m * g * h;
  for (double factor : {1.5, 0.7}) {
    auto w = makeWorld();
    const BodyId ground = w->addGroundPlane(0.0, 1.0, 0.0);
    BodyDesc d = boxDesc("hung", {0.1, 0.1, 0.1}, {0, 0, 1.0}, m);
    const BodyId b = *w->addBody(d);
    auto j = w->addFixedJoint(b, ground, w->centerOfMass(b), factor * load);
    ASSERT_TRUE(j.ok()) << j.message();
    w->step(1.0);
    if (factor > 1.0) {
      EXPECT_FALSE(w->broken(*j));
      EXPECT_NEAR(w->pose(b).translation().z, 1.0, 1e-3);
      // A blow of 5x the threshold must break it (the weld would have to cancel it within a step).
      w->applyImpulse(b, {5.0 * factor * load, 0, 0}, w->centerOfMass(b));
      w->step(0.1);
      EXPECT_TRUE(w->broken(*j));
    } else {
      EXPECT_TRUE(w->broken(*j));
      EXPECT_LT(w->pose(b).translation().z, 0.5);  // fell
    }
  }
  // Two bodies welded together move as one under gravity on the floor.
  auto w = makeWorld();
  w->addGroundPlane(0.0, 1.0, 0.0);
  const BodyId a = *w->addBody(boxDesc("a", {0.2, 0.2, 0.2}, {0, 0, 0}));
  const BodyId b = *w->addBody(boxDesc("b", {0.2, 0.2, 0.2}, {0, 0, 0.4}));
  auto j = w->addFixedJoint(a, b, {0, 0, 0.4}, std::numeric_limits<double>::infinity());
  ASSERT_TRUE(j.ok());
  w->setVelocity(a, {0, 1.0, 0}, {0, 0, 0});
  w->step(0.5);
  EXPECT_FALSE(w->broken(*j));
  EXPECT_NEAR(w->pose(b).translation().z - w->pose(a).translation().z, 0.4, 1e-3);
}

double peakSlip(double pgaOverMuG, double initialMass, double newMass) {
  // 1/240 s steps, mu = 0.4 against a friction-1 floor, 2 Hz sine for 2 s after 0.5 s of rest.
  auto w = makeWorld();
  w->addGroundPlane(0.0, 1.0, 0.0);
  BodyDesc d = boxDesc("block", {0.3, 0.3, 0.2}, {0, 0, 0}, initialMass);
  d.friction = 0.4;
  const BodyId b = *w->addBody(d);
  EXPECT_TRUE(w->setMass(b, newMass).ok());
  EXPECT_EQ(w->mass(b), newMass);
  w->step(0.5);
  const double x0 = w->pose(b).translation().x;
  w->setGroundMotion(test::SineMotion{pgaOverMuG * 0.4 * g, 2.0, 0.5, 2.0});
  double peak = 0.0;
  while (w->time() < 2.5) {
    w->step(w->options().fixedStep);
    peak = std::max(peak, std::abs(w->pose(b).translation().x - x0 - w->ground().displacement.x));
  }
  return peak;
}

TEST(World, SetMassChangesImpulseResponseNotFrictionThreshold) {
  // Zero gravity: an impulse J at the centre of mass gives v = J / m; off the centre,
  // omega = I^-1 (r x J) with I = m (a^2 + a^2) / 12 for a cube of side a = 0.4 m (inertia scales
  // with the mass: a uniform density change).
  WorldOptions space;
  space.gravity = {0, 0, 0};
  auto w = makeWorld(space);
  const BodyId b = *w->addBody(boxDesc("burning", {0.2, 0.2, 0.2}, {0, 0, 0}, 20.0));
  ASSERT_TRUE(w->setMass(b, 5.0).ok());
  const glm::dvec3 c = w->centerOfMass(b);
  w->applyImpulse(b, {10.0, 0, 0}, c);
  EXPECT_NEAR(w->linearVelocity(b).x, 2.0, 1e-12);
  w->applyImpulse(b, {10.0, 0, 0}, c + glm::dvec3(0, 0, 0.2));  // r x J = (0, 2, 0) N*m*s
  EXPECT_NEAR(w->angularVelocity(b).y, 2.0 / (5.0 * 0.32 / 12.0), 1e-9);

  // Coulomb friction is proportional to the normal force, so the sliding threshold and the slip do
  // not depend on the mass: a 100 kg block reduced to 25 kg behaves like the 100 kg one (within
  // 1 mm, the solver's convergence), sticking at 0.8 mu g and slipping at 1.5 mu g.
  const double heavyStick = peakSlip(0.8, 100.0, 100.0), lightStick = peakSlip(0.8, 100.0, 25.0);
  const double heavySlip = peakSlip(1.5, 100.0, 100.0), lightSlip = peakSlip(1.5, 100.0, 25.0);
  EXPECT_LT(heavyStick, 1e-3);
  EXPECT_LT(lightStick, 1e-3);
  EXPECT_GT(heavySlip, 0.01);
  EXPECT_NEAR(lightSlip, heavySlip, 1e-3);
}

TEST(World, ConcaveFurnitureFromTheSampleOffice) {
  // chair.glb / table.glb are concave (legs, seat, back). The decomposition has several parts and
  // less volume than the single hull (which fills the space under the seat); either shape stands on
  // the floor (tilt < 1 deg, sinks/floats < 5 mm: the hull margin is 4 mm).
  for (const char* name : {"chair.glb", "table.glb"}) {
    const auto path = bsvr::test::sourceDir() / "assets/models" / name;
    auto model = io::readGltf(path);
    ASSERT_TRUE(model.ok()) << model.message();
    const core::Mesh mesh = model->flatten();
    glm::vec3 lo, hi;
    ASSERT_TRUE(mesh.bounds(lo, hi));
    auto hull = shapeFromMesh(mesh);
    ASSERT_TRUE(hull.ok()) << hull.message();
    ShapeFromMeshOptions o;
    o.method = ShapeFromMeshOptions::Method::Decomposition;
    auto parts = shapeFromMesh(mesh, o);
    ASSERT_TRUE(parts.ok()) << parts.message();
    const auto hullMass = massProperties(*hull), partsMass = massProperties(*parts);
    ASSERT_TRUE(hullMass.ok() && partsMass.ok());
    std::cout << name << ": hull " << hullMass->volume << " m^3, " << parts->parts.size() << " parts "
              << partsMass->volume << " m^3, bounds z " << lo.z << ".." << hi.z << "\n";
    EXPECT_GE(parts->parts.size(), 2u);
    EXPECT_LT(partsMass->volume, 0.8 * hullMass->volume);
    for (const Shape* shape : {&*hull, &*parts}) {
      auto w = makeWorld();
      w->addGroundPlane(0.0, 1.0, 0.0);
      BodyDesc d;
      d.name = name;
      d.shape = *shape;
      d.mass = 8.0;
      d.pose = core::Pose(kIdentity, {0, 0, -double(lo.z)});  // lowest point on the floor
      auto id = w->addBody(d);
      ASSERT_TRUE(id.ok()) << id.message();
      w->step(2.0);
      const core::Pose p = w->pose(*id);
      EXPECT_LT(core::Pose::rotationAngle(p, d.pose) * 180.0 / std::numbers::pi, 1.0) << name;
      EXPECT_NEAR(p.translation().z, d.pose.translation().z, 5e-3) << name;
    }
  }
}

}  // namespace
}  // namespace bsvr::physics

namespace bsvr::physics {
namespace {
// A box dropped flat onto the floor lands on its whole face at once (Bullet's multipoint contact
// generation): it neither skids nor turns. Without it, the first corner to touch takes the whole
// impulse and the box ends centimetres away, turned by degrees.
TEST(World, ABoxDroppedFlatLandsWhereItFell) {
  auto w = std::move(createWorld({})).value();
  w->addGroundPlane(0.0, 1.0, 1.0);
  BodyDesc d;
  d.name = "box";
  d.shape = Shape::box({0.2, 0.2, 0.25}, core::Pose::fromXYYaw(0, 0, 0, 0.25));
  d.mass = 30.0;
  d.friction = 0.5;
  d.restitution = 0.1;
  d.pose = core::Pose::fromXYYaw(0.5, 0.0, 0.0, 0.2);
  auto id = w->addBody(d);
  ASSERT_TRUE(id.ok()) << id.message();
  w->step(2.0);
  const core::Pose p = w->pose(*id);
  EXPECT_NEAR(p.translation().x, 0.5, 0.01);
  EXPECT_NEAR(p.translation().y, 0.0, 0.01);
  EXPECT_NEAR(p.translation().z, 0.0, 0.005);
  EXPECT_LT(glm::degrees(core::Pose::rotationAngle(p, core::Pose::fromXYYaw(0.5, 0, 0, 0))), 1.5);
}
}  // namespace
}  // namespace bsvr::physics
