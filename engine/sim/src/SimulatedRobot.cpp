#include "bsvr/sim/SimulatedRobot.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "bsvr/io/Gltf.h"
#include "bsvr/io/MapServer.h"
#include "bsvr/render/PinholeProjection.h"
#include "bsvr/render/Renderer.h"
#include "bsvr/core/Equirectangular.h"
#include "KinectNoise.h"

namespace bsvr::sim {

struct SimulatedRobot::Graphics {
  std::unique_ptr<render::OffscreenContext> context;
  std::unique_ptr<render::Renderer> renderer;
  render::ModelHandle building;
};

namespace {

constexpr double kRgbdNear = 0.1, kRgbdFar = 20.0;
constexpr double kPanoNear = 0.05, kPanoFar = 200.0;
const glm::vec4 kClearColour(0.5f, 0.5f, 0.5f, 1.0f);

// Independent streams per sensor from the one seed, so that e.g. an extra panorama does not change
// the laser noise that follows.
std::mt19937_64 stream(std::uint64_t seed, std::uint64_t which) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(which)};
  return std::mt19937_64(seq);
}

double wrapAngle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

core::Status validateOptions(const SimOptions& o) {
  auto bad = [](const char* field, auto value, const char* why) {
    return core::fail("sim::SimulatedRobot::create(): SimOptions.{} = {}: {}", field, value, why);
  };
  if (!(o.maxSpeed > 0)) return bad("maxSpeed", o.maxSpeed, "must be positive");
  if (!(o.maxTurnRate > 0)) return bad("maxTurnRate", o.maxTurnRate, "must be positive");
  if (!(o.robotRadius > 0)) return bad("robotRadius", o.robotRadius, "must be positive");
  if (!(o.subStep > 0 && o.subStep <= 0.1)) return bad("subStep", o.subStep, "must be in (0, 0.1] s");
  if (o.rgbd.width < 8 || o.rgbd.height < 8 || o.rgbd.width > 8192 || o.rgbd.height > 8192 || !(o.rgbd.fx > 0) ||
      !(o.rgbd.fy > 0))
    return bad("rgbd", fmt::format("{}x{} fx {} fy {}", o.rgbd.width, o.rgbd.height, o.rgbd.fx, o.rgbd.fy),
               "needs 8..8192 pixels a side and positive focal lengths");
  if (o.panoramaWidth < 8 || o.panoramaWidth % 2 != 0 || o.panoramaWidth > 16384)
    return bad("panoramaWidth", o.panoramaWidth, "must be even and in 8..16384");
  if (o.cubeFaceSize < 0 || o.cubeFaceSize > 8190) return bad("cubeFaceSize", o.cubeFaceSize, "must be in 0..8190");
  if (o.rgbdTilt.present &&
      !(o.rgbdTilt.min <= 0 && o.rgbdTilt.max >= 0 && o.rgbdTilt.rate > 0 && o.rgbdTilt.encoderStep >= 0 &&
        o.rgbdTilt.max - o.rgbdTilt.min < std::numbers::pi))
    return bad("rgbdTilt", fmt::format("{}..{} rad at {} rad/s", o.rgbdTilt.min, o.rgbdTilt.max, o.rgbdTilt.rate),
               "needs min <= 0 <= max (less than 180 deg apart), a positive rate and encoderStep >= 0");
  if (o.lasers.empty()) return bad("lasers", "[]", "needs at least one laser");
  for (const auto& l : o.lasers) {
    if (!(l.increment > 0) || !(l.fieldOfView > 0) || l.fieldOfView > 2 * std::numbers::pi + 1e-9)
      return bad("lasers", l.name, "increment and field of view must be positive, field of view <= 360 deg");
    if (!(l.rangeMin >= 0) || !(l.rangeMax > l.rangeMin)) return bad("lasers", l.name, "needs 0 <= rangeMin < rangeMax");
  }
  if (!(o.depth.minDepth > 0) || !(o.depth.maxDepth > o.depth.minDepth))
    return bad("depth.minDepth", o.depth.minDepth, "needs 0 < minDepth < maxDepth");
  if (!(o.depth.dropoutRate >= 0 && o.depth.dropoutRate < 1)) return bad("depth.dropoutRate", o.depth.dropoutRate, "must be in [0, 1)");
  return {};
}

// The free cell farthest from any non-free cell (two-pass 3-4 chamfer distance), lowest index on ties.
std::optional<glm::dvec2> farthestFreeCell(const core::OccupancyGrid& grid) {
  const int w = grid.width(), h = grid.height();
  const int inf = std::numeric_limits<int>::max() / 4;
  std::vector<int> d(static_cast<std::size_t>(w) * h, inf);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (grid.state(x, y) != core::CellState::Free) d[grid.index(x, y)] = 0;
  auto at = [&](int x, int y) { return (x < 0 || y < 0 || x >= w || y >= h) ? 0 : d[grid.index(x, y)]; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int& v = d[grid.index(x, y)];
      v = std::min({v, at(x - 1, y) + 3, at(x, y - 1) + 3, at(x - 1, y - 1) + 4, at(x + 1, y - 1) + 4});
    }
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x) {
      int& v = d[grid.index(x, y)];
      v = std::min({v, at(x + 1, y) + 3, at(x, y + 1) + 3, at(x + 1, y + 1) + 4, at(x - 1, y + 1) + 4});
    }
  int best = 0;
  std::optional<glm::dvec2> where;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (d[grid.index(x, y)] > best) {
        best = d[grid.index(x, y)];
        where = grid.cellCentre(x, y);
      }
  return where;
}

// The six cube faces as OpenCV camera frames in the panorama frame (x forward, y left, z up):
// columns are the camera's x (right), y (down), z (forward) axes.
std::array<glm::dmat3, 6> cubeFaces() {
  using V = glm::dvec3;
  auto face = [](V z, V y) { return glm::dmat3(glm::cross(y, z), y, z); };
  return {face(V(1, 0, 0), V(0, 0, -1)), face(V(0, 1, 0), V(0, 0, -1)), face(V(-1, 0, 0), V(0, 0, -1)),
          face(V(0, -1, 0), V(0, 0, -1)), face(V(0, 0, 1), V(1, 0, 0)), face(V(0, 0, -1), V(-1, 0, 0))};
}

}  // namespace

SimulatedRobot::~SimulatedRobot() = default;

core::Result<std::unique_ptr<SimulatedRobot>> SimulatedRobot::create(const SimOptions& options,
                                                                   const std::filesystem::path& buildingDir) {
  if (auto st = validateOptions(options); !st) return st.error();
  const auto truthPath = buildingDir / "truth.glb";
  const auto gridPath = buildingDir / "grid.yaml";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(truthPath, ec))
    return core::fail("sim::SimulatedRobot::create(): {}: not found (expected `bsvr building generate` output)",
                      truthPath.string());
  auto model = io::readGltf(truthPath);
  if (!model) return core::fail("sim::SimulatedRobot::create(): {}", model.message());
  auto grid = io::readMapYaml(gridPath);
  if (!grid) return core::fail("sim::SimulatedRobot::create(): {}", grid.message());

  std::unique_ptr<SimulatedRobot> r(new SimulatedRobot());
  r->m_options = options;
  r->m_grid = std::move(*grid);
  r->m_model = std::move(*model);
  const core::Mesh mesh = r->m_model.flatten();
  if (mesh.triangleCount() == 0)
    return core::fail("sim::SimulatedRobot::create(): {}: the model has no triangles", truthPath.string());

  std::vector<Segment2> collision;
  for (const auto& laser : options.lasers) {
    auto segs = sliceMesh(mesh, laser.mount.translation().z);
    collision.insert(collision.end(), segs.begin(), segs.end());
    r->m_laserMaps.emplace_back(std::move(segs));
  }
  for (double hgt : options.collisionHeights) {
    auto segs = sliceMesh(mesh, hgt);
    collision.insert(collision.end(), segs.begin(), segs.end());
  }
  r->m_collision = SegmentMap(std::move(collision));
  if (r->m_collision.empty())
    return core::fail("sim::SimulatedRobot::create(): {}: no wall cuts the laser/collision planes", truthPath.string());

  StartPose start;
  if (options.start) {
    start = *options.start;
  } else {
    auto spot = farthestFreeCell(r->m_grid);
    if (!spot) return core::fail("sim::SimulatedRobot::create(): {}: the grid has no free cell to start on", gridPath.string());
    start = {spot->x, spot->y, 0.0};
  }
  if (auto st = r->setTruePose(start.x, start.y, start.yaw); !st)
    return core::fail("sim::SimulatedRobot::create(): start pose: {}", st.message());

  r->m_odometryRng = stream(options.seed, 1);
  r->m_laserRng = stream(options.seed, 2);
  r->m_depthRng = stream(options.seed, 3);

  auto& cal = r->m_calibration;
  cal.rgbd = options.rgbd;
  cal.rgbdMount = options.rgbdMount;
  cal.rgbdTilt = options.rgbdTilt;
  cal.panoramaMount = options.panoramaMount;
  cal.maxSpeed = options.maxSpeed;
  cal.maxTurnRate = options.maxTurnRate;
  cal.depthUnitsPerMetre = options.depthUnitsPerMetre;
  for (const auto& l : options.lasers) {
    core::LaserScan s;
    s.sensor = l.name;
    s.mount = l.mount;
    const auto beams = static_cast<std::size_t>(std::llround(l.fieldOfView / l.increment)) + 1;
    s.angleIncrement = l.increment;
    s.angleMin = -0.5 * l.increment * static_cast<double>(beams - 1);
    s.rangeMin = l.rangeMin;
    s.rangeMax = l.rangeMax;
    cal.lasers.push_back(s);
  }
  return r;
}

core::Status SimulatedRobot::setTruePose(double x, double y, double yaw) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw))
    return core::fail("sim::SimulatedRobot::setTruePose(): ({}, {}, {}) is not finite", x, y, yaw);
  if (auto d = m_collision.nearestWithin({x, y}, m_options.robotRadius))
    return core::fail("sim::SimulatedRobot::setTruePose(): ({:.3f}, {:.3f}) is {:.3f} m from a wall, closer than the "
                      "robot radius {} m", x, y, *d, m_options.robotRadius);
  int cx = 0, cy = 0;
  if (!m_grid.worldToCell({x, y}, cx, cy) || m_grid.state(cx, cy) == core::CellState::Unknown)
    return core::fail("sim::SimulatedRobot::setTruePose(): ({:.3f}, {:.3f}) is outside the building", x, y);
  m_truePose = core::Pose::fromXYYaw(x, y, wrapAngle(yaw));
  return {};
}

bool SimulatedRobot::collides(const glm::dvec2& p) const {
  return m_collision.intersectsCircle(p, m_options.robotRadius);
}

const SegmentMap& SimulatedRobot::laserGeometry(std::size_t laser) const {
  BSVR_ASSERT(laser < m_laserMaps.size(), "SimulatedRobot::laserGeometry(): no such laser");
  return m_laserMaps[laser];
}

// ------------------------------------------------------------------------------------------ motion

void SimulatedRobot::drive(double v, double omega, double dt) {
  m_bumped = false;
  if (!(dt > 0) || !std::isfinite(dt) || !std::isfinite(v) || !std::isfinite(omega)) return;
  v = std::clamp(v, -m_options.maxSpeed, m_options.maxSpeed);
  omega = std::clamp(omega, -m_options.maxTurnRate, m_options.maxTurnRate);
  const int steps = std::max(1, static_cast<int>(std::ceil(dt / m_options.subStep - 1e-9)));
  const double h = dt / steps;
  const auto& on = m_options.odometry;
  std::normal_distribution<double> unit(0.0, 1.0);
  double x = m_truePose.translation().x, y = m_truePose.translation().y, th = m_truePose.yaw();
  double ox = m_odometry.translation().x, oy = m_odometry.translation().y, oth = m_odometry.yaw();
  for (int i = 0; i < steps; ++i) {
    double ds = v * h;
    const double dth = omega * h;
    // Exact arc of a differential drive with constant (v, omega) over the sub-step.
    auto advance = [](double px, double py, double pth, double s, double a, double& nx, double& ny) {
      if (std::abs(a) < 1e-12) {
        nx = px + s * std::cos(pth);
        ny = py + s * std::sin(pth);
      } else {
        const double rad = s / a;
        nx = px + rad * (std::sin(pth + a) - std::sin(pth));
        ny = py - rad * (std::cos(pth + a) - std::cos(pth));
      }
    };
    double nx = x, ny = y;
    advance(x, y, th, ds, dth, nx, ny);
    if (ds != 0.0 && collides({nx, ny})) {
      // A bumper contact: the base stops translating (turning in place cannot hit anything, the
      // footprint is a circle). The stalled wheels report no travel.
      m_bumped = true;
      ds = 0.0;
      nx = x;
      ny = y;
    }
    x = nx;
    y = ny;
    th = wrapAngle(th + dth);

    // Wheel odometry of the motion that actually happened.
    double ods = ds * (1.0 + on.scaleError);
    double odth = dth * (1.0 + on.turnScaleError) + on.yawDriftPerMetre * std::abs(ds);
    if (m_options.noise) {
      ods += on.translationSigma * std::sqrt(std::abs(ds)) * unit(m_odometryRng);
      odth += std::sqrt(on.rotationSigma * on.rotationSigma * std::abs(dth) +
                        on.rotationPerMetreSigma * on.rotationPerMetreSigma * std::abs(ds)) *
              unit(m_odometryRng);
    }
    advance(ox, oy, oth, ods, odth, ox, oy);
    oth = wrapAngle(oth + odth);
  }
  m_truePose = core::Pose::fromXYYaw(x, y, th);
  m_odometry = core::Pose::fromXYYaw(ox, oy, oth);
  m_time += dt;
  if (m_calibration.rgbdTilt.present) {
    const double step = m_calibration.rgbdTilt.rate * dt;
    m_tilt += std::clamp(m_tiltCommand - m_tilt, -step, step);
  }
}

void SimulatedRobot::setCameraTilt(double radians) {
  const core::CameraTiltUnit& u = m_calibration.rgbdTilt;
  if (!u.present || !std::isfinite(radians)) return;
  m_tiltCommand = std::clamp(radians, u.min, u.max);
}

double SimulatedRobot::cameraTilt() const {
  const core::CameraTiltUnit& u = m_calibration.rgbdTilt;
  if (!u.present) return 0.0;
  return u.encoderStep > 0 ? u.encoderStep * std::round(m_tilt / u.encoderStep) : m_tilt;
}

// ------------------------------------------------------------------------------------------ lasers

std::vector<core::LaserScan> SimulatedRobot::scan() {
  std::vector<core::LaserScan> out;
  std::normal_distribution<double> unit(0.0, 1.0);
  for (std::size_t l = 0; l < m_options.lasers.size(); ++l) {
    const auto& cfg = m_options.lasers[l];
    core::LaserScan s = m_calibration.lasers[l];
    s.timestamp = m_time;
    const core::Pose world = m_truePose * cfg.mount;
    const glm::dvec2 origin(world.translation());
    const std::size_t beams = static_cast<std::size_t>(std::llround(cfg.fieldOfView / cfg.increment)) + 1;
    s.ranges.resize(beams);
    for (std::size_t i = 0; i < beams; ++i) {
      const double a = s.angle(i);
      const glm::dvec3 d3 = world.rotate({std::cos(a), std::sin(a), 0.0});
      const glm::dvec2 dir = glm::normalize(glm::dvec2(d3));
      auto hit = m_laserMaps[l].castRay(origin, dir, cfg.rangeMax);
      double r = std::numeric_limits<double>::quiet_NaN();
      if (hit) {
        r = *hit;
        if (m_options.noise) r += (cfg.sigmaConstant + cfg.sigmaProportional * r) * unit(m_laserRng);
        if (r < cfg.rangeMin || r > cfg.rangeMax) r = std::numeric_limits<double>::quiet_NaN();
      }
      s.ranges[i] = static_cast<float>(r);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// ------------------------------------------------------------------------------------------ cameras

core::Status SimulatedRobot::ensureGraphics() {
  if (m_graphics) return {};
  auto g = std::make_unique<Graphics>();
  auto ctx = render::OffscreenContext::create(m_options.rgbd.width, m_options.rgbd.height);
  if (!ctx) return ctx.error();
  g->context = std::move(*ctx);
  auto renderer = render::Renderer::create(*g->context);
  if (!renderer) return renderer.error();
  g->renderer = std::move(*renderer);
  auto handle = g->renderer->upload(m_model);
  if (!handle) return handle.error();
  g->building = *handle;
  m_graphics = std::move(g);
  return {};
}

core::Status SimulatedRobot::renderView(const core::CameraIntrinsics& k, const core::Pose& cameraToWorld,
                                       double nearPlane, double farPlane) {
  auto& g = *m_graphics;
  if (g.context->width() != k.width || g.context->height() != k.height)
    if (auto st = g.context->resize(k.width, k.height); !st) return st;
  g.renderer->beginFrame(render::viewFromCameraPose(cameraToWorld),
                         render::projectionFromIntrinsics(k, static_cast<float>(nearPlane), static_cast<float>(farPlane)),
                         kClearColour);
  g.renderer->draw(g.building);
  g.renderer->endFrame();
  return {};
}

core::Result<core::RgbdFrame> SimulatedRobot::captureRgbd() {
  if (auto st = ensureGraphics(); !st) return core::fail("sim::SimulatedRobot::captureRgbd(): {}", st.message());
  const auto& k = m_options.rgbd;
  if (auto st = renderView(k, trueRgbdPose(), kRgbdNear, kRgbdFar); !st)
    return core::fail("sim::SimulatedRobot::captureRgbd(): {}", st.message());
  core::RgbdFrame f;
  f.timestamp = m_time;
  if (m_calibration.rgbdTilt.present) f.tilt = cameraTilt();
  f.rgb = m_graphics->renderer->readPixels();
  f.depth = m_graphics->renderer->readDepth();
  const bool artefacts = m_options.noise || m_options.depthArtefactsWithoutNoise;
  if (artefacts) applyKinectDepthModel(f.depth, m_options.depth, m_options.noise, m_depthRng);
  if (m_options.noise) addColourNoise(f.rgb, m_options.depth.colourSigma, m_depthRng);
  return f;
}

core::Result<core::Panorama> SimulatedRobot::capturePanorama() {
  if (auto st = ensureGraphics(); !st) return core::fail("sim::SimulatedRobot::capturePanorama(): {}", st.message());
  const int W = m_options.panoramaWidth, H = W / 2;
  const int n = m_options.cubeFaceSize > 0 ? m_options.cubeFaceSize : std::max(8, W / 4);
  // Each face is rendered one pixel wider on every side than its 90 degrees, so bilinear lookups
  // near a face border read real neighbours instead of clamping (no seams).
  const int size = n + 2;
  const auto k = core::CameraIntrinsics::pinhole(size, size, 0.5 * n, 0.5 * n, 0.5 * (size - 1), 0.5 * (size - 1));
  const auto faces = cubeFaces();
  const core::Pose pano = truePanoramaPose();
  std::array<core::ImageU8, 6> images;
  for (int f = 0; f < 6; ++f) {
    glm::dmat4 m(faces[f]);
    const core::Pose faceToWorld = pano * core::Pose::fromMatrix(m);
    if (auto st = renderView(k, faceToWorld, kPanoNear, kPanoFar); !st)
      return core::fail("sim::SimulatedRobot::capturePanorama(): {}", st.message());
    images[f] = m_graphics->renderer->readPixels();
  }
  core::Panorama p;
  p.timestamp = m_time;
  p.image = core::ImageU8(W, H, 3);
  std::vector<double> cosAz(W), sinAz(W);
  for (int c = 0; c < W; ++c) {
    const glm::dvec3 d = core::equirectDirection(c + 0.5, H / 2.0, W, H);
    cosAz[c] = d.x;
    sinAz[c] = d.y;
  }
  for (int row = 0; row < H; ++row) {
    const double el = std::numbers::pi * (0.5 - (row + 0.5) / H);
    const double ce = std::cos(el), se = std::sin(el);
    for (int c = 0; c < W; ++c) {
      const glm::dvec3 d(ce * cosAz[c], ce * sinAz[c], se);
      // The face whose axis is nearest the direction: |x/z|, |y/z| <= 1 there.
      const double ax = std::abs(d.x), ay = std::abs(d.y), az = std::abs(d.z);
      int f;
      if (ax >= ay && ax >= az) f = d.x > 0 ? 0 : 2;
      else if (ay >= az) f = d.y > 0 ? 1 : 3;
      else f = d.z > 0 ? 4 : 5;
      const glm::dvec3 q = glm::transpose(faces[f]) * d;
      const double u = k.fx * q.x / q.z + k.cx, v = k.fy * q.y / q.z + k.cy;
      const int u0 = std::clamp(static_cast<int>(std::floor(u)), 0, size - 2);
      const int v0 = std::clamp(static_cast<int>(std::floor(v)), 0, size - 2);
      const double fu = u - u0, fv = v - v0;
      const auto& img = images[f];
      for (int ch = 0; ch < 3; ++ch) {
        const double top = (1 - fu) * img.at(u0, v0, ch) + fu * img.at(u0 + 1, v0, ch);
        const double bottom = (1 - fu) * img.at(u0, v0 + 1, ch) + fu * img.at(u0 + 1, v0 + 1, ch);
        p.image.at(c, row, ch) = static_cast<std::uint8_t>(std::lround(std::clamp((1 - fv) * top + fv * bottom, 0.0, 255.0)));
      }
    }
  }
  return p;
}

}  // namespace bsvr::sim
