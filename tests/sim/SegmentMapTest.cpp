// Mesh slicing and the segment grid: exact against a hand-made box, and agreement with brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bsvr/sim/SegmentMap.h"

namespace bsvr::sim {
namespace {

// An axis-aligned box [lo, hi] as 12 triangles.
core::Mesh box(glm::vec3 lo, glm::vec3 hi) {
  core::Mesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  m.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
  return m;
}

TEST(SegmentMap, SliceOfABoxIsItsOutline) {
  const auto segs = sliceMesh(box({1, 2, 0}, {3, 5, 2}), 0.7);
  ASSERT_EQ(segs.size(), 8u);  // two triangles per side face
  double length = 0;
  for (const auto& s : segs) {
    length += glm::length(s.b - s.a);
    for (const auto& p : {s.a, s.b}) {
      const bool onX = std::abs(p.x - 1) < 1e-12 || std::abs(p.x - 3) < 1e-12;
      const bool onY = std::abs(p.y - 2) < 1e-12 || std::abs(p.y - 5) < 1e-12;
      EXPECT_TRUE(onX || onY);
    }
  }
  EXPECT_NEAR(length, 10.0, 1e-12);
  EXPECT_TRUE(sliceMesh(box({1, 2, 0}, {3, 5, 2}), 2.5).empty());
}

TEST(SegmentMap, RayCastsMatchBruteForce) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5, 5);
  std::vector<Segment2> segs;
  for (int i = 0; i < 300; ++i) {
    const glm::dvec2 a(u(rng), u(rng));
    segs.push_back({a, a + 0.3 * glm::dvec2(u(rng), u(rng))});
  }
  const SegmentMap map(segs, 0.4);
  for (int i = 0; i < 2000; ++i) {
    const glm::dvec2 o(u(rng), u(rng));
    const double a = u(rng);
    const glm::dvec2 d(std::cos(a), std::sin(a));
    double best = 1e300;
    for (const auto& s : segs) {
      const glm::dvec2 e = s.b - s.a, w = s.a - o;
      const double den = d.x * e.y - d.y * e.x;
      if (den == 0) continue;
      const double t = (w.x * e.y - w.y * e.x) / den, v = (w.x * d.y - w.y * d.x) / den;
      if (t >= 0 && v >= 0 && v <= 1) best = std::min(best, t);
    }
    const auto hit = map.castRay(o, d, 6.0);
    if (best <= 6.0) {
      ASSERT_TRUE(hit) << i;
      EXPECT_NEAR(*hit, best, 1e-12) << i;
    } else {
      EXPECT_FALSE(hit) << i;
    }
    // Circle contact against brute force.
    double nearest = 1e300;
    for (const auto& s : segs) {
      const glm::dvec2 e = s.b - s.a;
      const double t = std::clamp(glm::dot(o - s.a, e) / glm::dot(e, e), 0.0, 1.0);
      nearest = std::min(nearest, glm::length(o - (s.a + t * e)));
    }
    const auto within = map.nearestWithin(o, 0.2);
    EXPECT_EQ(within.has_value(), nearest <= 0.2) << i;
    if (within) EXPECT_NEAR(*within, nearest, 1e-12);
  }
}

}  // namespace
}  // namespace bsvr::sim
