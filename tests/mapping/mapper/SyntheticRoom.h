// A ray-cast RGB-D camera in an analytic room for the mapper's tests: an axis-aligned box room
// (inside faces) with an axis-aligned pillar, every surface textured with a blocky random pattern
// (so ORB finds corners), depth with Kinect-like noise sigma = noise * z^2. Exact ground truth.
#pragma once
#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "bsvr/core/CameraIntrinsics.h"
#include "bsvr/core/Image.h"
#include "bsvr/core/OccupancyGrid.h"
#include "bsvr/core/Pose.h"

namespace bsvr::test {

struct SyntheticRoom {
  glm::dvec3 roomMin{0.0, 0.0, 0.0}, roomMax{6.0, 4.0, 2.6};
  glm::dvec3 pillarMin{2.0, 1.0, 0.0}, pillarMax{2.5, 1.6, 1.2};
  core::CameraIntrinsics intrinsics = core::CameraIntrinsics::pinhole(320, 240, 262.5, 262.5, 159.5, 119.5);
  double depthNoise = 0.0015;  // metres at 1 m

  // Camera optical frame (x right, y down, z forward) looking along `forward` (world), no roll.
  static core::Pose lookAlong(const glm::dvec3& eye, const glm::dvec3& forward) {
    const glm::dvec3 z = glm::normalize(forward);
    const glm::dvec3 x = glm::normalize(glm::cross(z, glm::dvec3(0, 0, 1)));
    const glm::dvec3 y = glm::cross(z, x);
    glm::dmat4 m(1.0);
    m[0] = glm::dvec4(x, 0);
    m[1] = glm::dvec4(y, 0);
    m[2] = glm::dvec4(z, 0);
    m[3] = glm::dvec4(eye, 1);
    return core::Pose::fromMatrix(m);
  }

  // Distance along the (unit) ray to the first surface; the hit point's texture value in `grey`.
  double cast(const glm::dvec3& o, const glm::dvec3& d, glm::dvec3& hit) const {
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {  // room, from inside: the exit face
      if (std::abs(d[a]) < 1e-12) continue;
      const double ta = ((d[a] > 0 ? roomMax[a] : roomMin[a]) - o[a]) / d[a];
      if (ta > 0) t = std::min(t, ta);
    }
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();  // pillar, slab method
    bool pillar = true;
    for (int a = 0; a < 3 && pillar; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        if (o[a] < pillarMin[a] || o[a] > pillarMax[a]) pillar = false;
        continue;
      }
      double ta = (pillarMin[a] - o[a]) / d[a], tb = (pillarMax[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) pillar = false;
    }
    if (pillar && t0 > 0 && t0 < t) t = t0;
    hit = o + d * t;
    return t;
  }

  static std::uint8_t texture(const glm::dvec3& p, int channel) {
    // Blocks of 8 cm and 3 cm, hashed: strong corners everywhere, different per channel.
    auto hash = [](std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t s) {
      std::uint64_t h = static_cast<std::uint64_t>(a * 73856093) ^ static_cast<std::uint64_t>(b * 19349663) ^
                        static_cast<std::uint64_t>(c * 83492791) ^ static_cast<std::uint64_t>(s * 2654435761u);
      h ^= h >> 13;
      h *= 0x5bd1e995;
      h ^= h >> 15;
      return static_cast<int>(h & 0xFF);
    };
    const int coarse = hash(static_cast<std::int64_t>(std::floor(p.x / 0.08)), static_cast<std::int64_t>(std::floor(p.y / 0.08)),
                            static_cast<std::int64_t>(std::floor(p.z / 0.08)), channel);
    const int fine = hash(static_cast<std::int64_t>(std::floor(p.x / 0.03)), static_cast<std::int64_t>(std::floor(p.y / 0.03)),
                          static_cast<std::int64_t>(std::floor(p.z / 0.03)), channel + 7);
    return static_cast<std::uint8_t>((coarse * 3 + fine) / 4);
  }

  void render(const core::Pose& worldFromCamera, std::uint64_t seed, core::ImageU8& rgb, core::ImageF& depth) const {
    const int w = intrinsics.width, h = intrinsics.height;
    rgb = core::ImageU8(w, h, 3, 0);
    depth = core::ImageF(w, h, 1, 0.0f);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    const glm::dvec3 o = worldFromCamera.translation();
    for (int v = 0; v < h; ++v)
      for (int u = 0; u < w; ++u) {
        const glm::dvec3 ray((u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, 1.0);
        const glm::dvec3 d = worldFromCamera.rotate(glm::normalize(ray));
        glm::dvec3 hit;
        const double t = cast(o, d, hit);
        const double z = t / glm::length(ray);  // depth along the optical axis
        for (int c = 0; c < 3; ++c) rgb.at(u, v, c) = texture(hit, c);
        depth.at(u, v) = static_cast<float>(z + depthNoise * z * z * noise(rng));
      }
  }

  // Occupancy grid as a laser would build it (5 cm): the cells that contain a wall's or the
  // pillar's surface are occupied, the room's other cells free, the outside unknown. The grid is
  // offset by a third of a cell so that no surface falls on a cell boundary.
  core::OccupancyGrid grid(double res = 0.05) const {
    const int w = static_cast<int>((roomMax.x - roomMin.x + 1.0) / res), h = static_cast<int>((roomMax.y - roomMin.y + 1.0) / res);
    core::OccupancyGrid g(w, h, res, core::Pose::fromXYYaw(roomMin.x - 0.5 + res / 3, roomMin.y - 0.5 + res / 3, 0.0));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::dvec2 c = g.cellCentre(x, y);
        const glm::dvec2 lo = c - 0.5 * res, hi = c + 0.5 * res;
        auto spans = [&](double v, int axis) { return lo[axis] <= v && v < hi[axis]; };
        auto overlaps = [&](double a, double b, int axis) { return hi[axis] > a && lo[axis] < b; };
        const bool roomWall = ((spans(roomMin.x, 0) || spans(roomMax.x, 0)) && overlaps(roomMin.y, roomMax.y, 1)) ||
                              ((spans(roomMin.y, 1) || spans(roomMax.y, 1)) && overlaps(roomMin.x, roomMax.x, 0));
        const bool pillarWall =
            ((spans(pillarMin.x, 0) || spans(pillarMax.x, 0)) && overlaps(pillarMin.y, pillarMax.y, 1)) ||
            ((spans(pillarMin.y, 1) || spans(pillarMax.y, 1)) && overlaps(pillarMin.x, pillarMax.x, 0));
        const bool inside = c.x > roomMin.x && c.x < roomMax.x && c.y > roomMin.y && c.y < roomMax.y;
        const bool inPillar = c.x > pillarMin.x && c.x < pillarMax.x && c.y > pillarMin.y && c.y < pillarMax.y;
        g.setProbability(x, y, roomWall || pillarWall ? 0.95 : inPillar || !inside ? 0.5 : 0.05);
      }
    return g;
  }

  // Distance from a point to the nearest surface of the room or the pillar.
  double surfaceDistance(const glm::dvec3& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) d = std::min({d, std::abs(p[a] - roomMin[a]), std::abs(p[a] - roomMax[a])});
    glm::dvec3 q = glm::clamp(p, pillarMin, pillarMax);
    const bool insidePillar = q == p;
    if (!insidePillar) d = std::min(d, glm::length(p - q));
    else
      for (int a = 0; a < 3; ++a) d = std::min({d, p[a] - pillarMin[a], pillarMax[a] - p[a]});
    return d;
  }
};

}  // namespace bsvr::test
