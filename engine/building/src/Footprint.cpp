#include "Footprint.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <limits>

#include "bsvr/building/GeneratedBuilding.h"

namespace bsvr::building {

void OrientedRect::corners(glm::dvec2 out[4]) const {
  const glm::dvec2 a = axis * halfLength, n = normal() * halfWidth;
  out[0] = centre - a - n;
  out[1] = centre + a - n;
  out[2] = centre + a + n;
  out[3] = centre - a + n;
}

namespace {
// Overlap of the projections of a and b on `dir`.
double projectedOverlap(const OrientedRect& a, const OrientedRect& b, const glm::dvec2& dir) {
  auto extent = [&](const OrientedRect& r) {
    return r.halfLength * std::abs(glm::dot(r.axis, dir)) + r.halfWidth * std::abs(glm::dot(r.normal(), dir));
  };
  const double d = std::abs(glm::dot(b.centre - a.centre, dir));
  return extent(a) + extent(b) - d;
}
}  // namespace

bool overlaps(const OrientedRect& a, const OrientedRect& b, double tolerance) {
  for (const glm::dvec2& dir : {a.axis, a.normal(), b.axis, b.normal()})
    if (projectedOverlap(a, b, dir) <= tolerance) return false;
  return true;
}

bool contains(const OrientedRect& r, const glm::dvec2& p, double tolerance) {
  const glm::dvec2 d = p - r.centre;
  return std::abs(glm::dot(d, r.axis)) <= r.halfLength + tolerance &&
         std::abs(glm::dot(d, r.normal())) <= r.halfWidth + tolerance;
}

WallFrame wallFrame(const WallSpec& wall) {
  WallFrame f;
  f.origin = wall.from;
  f.length = wall.length();
  f.axis = f.length > 0 ? (wall.to - wall.from) / f.length : glm::dvec2(1, 0);
  f.normal = {-f.axis.y, f.axis.x};
  f.thickness = wall.thickness;
  return f;
}

OrientedRect wallPieceRect(const WallSpec& wall, double lo, double hi) {
  const WallFrame f = wallFrame(wall);
  OrientedRect r;
  r.centre = f.at((lo + hi) / 2, 0.0);
  r.axis = f.axis;
  r.halfLength = (hi - lo) / 2;
  r.halfWidth = wall.thickness / 2;
  return r;
}

OrientedRect wallRect(const WallSpec& wall) {
  return wallPieceRect(wall, -wall.thickness / 2, wall.length() + wall.thickness / 2);
}

std::vector<Junction> junctionsOf(const Description& d, std::size_t i) {
  std::vector<Junction> out;
  const WallSpec& wi = d.walls[i];
  const WallFrame fi = wallFrame(wi);
  const OrientedRect ri = wallRect(wi);
  constexpr double kEps = 1e-6;
  for (std::size_t j = 0; j < d.walls.size(); ++j) {
    if (j == i) continue;
    const WallSpec& wj = d.walls[j];
    const WallFrame fj = wallFrame(wj);
    const double sinAngle = std::abs(fi.axis.x * fj.axis.y - fi.axis.y * fj.axis.x);
    if (sinAngle < 1e-6) continue;  // a collinear continuation is just more wall
    const double half = wj.thickness / 2 / sinAngle;
    bool endTouches = false;
    // An end of wall j on wall i: a corner or a T seen from i.
    for (int e = 0; e < 2; ++e) {
      const glm::dvec2 p = e == 0 ? wj.from : wj.to;
      if (!contains(ri, p, kEps)) continue;
      endTouches = true;
      const double s = glm::dot(p - fi.origin, fi.axis);
      const glm::dvec2 into = e == 0 ? fj.axis : -fj.axis;  // from the junction along wall j
      Junction jn;
      jn.wall = j;
      jn.lo = s - half;
      jn.hi = s + half;
      jn.side = glm::dot(into, fi.normal) > 0 ? 1 : -1;
      out.push_back(jn);
    }
    if (endTouches) continue;
    // An end of wall i inside wall j (i runs into the side of j): both faces of i end there.
    const OrientedRect rj = wallRect(wj);
    for (int e = 0; e < 2; ++e) {
      const glm::dvec2 p = e == 0 ? wi.from : wi.to;
      if (!contains(rj, p, kEps)) continue;
      Junction jn;
      jn.wall = j;
      const double s = e == 0 ? 0.0 : fi.length;
      jn.lo = e == 0 ? -std::numeric_limits<double>::infinity() : s - half;
      jn.hi = e == 0 ? s + half : std::numeric_limits<double>::infinity();
      jn.side = 0;
      out.push_back(jn);
    }
  }
  return out;
}

bool endBuried(const Description& d, std::size_t i, bool atEnd) {
  const WallSpec& w = d.walls[i];
  const WallFrame f = wallFrame(w);
  const double s = atEnd ? f.length + w.thickness / 2 : -w.thickness / 2;
  const glm::dvec2 a = f.at(s, -w.thickness / 2), b = f.at(s, w.thickness / 2);
  for (std::size_t j = 0; j < d.walls.size(); ++j) {
    if (j == i) continue;
    const OrientedRect r = wallRect(d.walls[j]);
    if (contains(r, a, 1e-6) && contains(r, b, 1e-6)) return true;
  }
  return false;
}

double markerQuadSide(const Description& d) {
  const int modules = markerModules(d.markerDictionary);
  return modules > 0 ? d.markerSize * (modules + 2) / modules : d.markerSize;
}

OrientedRect markerRect(const FurnitureSpot& spot, double side) {
  const double yaw = spot.yawDeg * std::numbers::pi / 180.0;
  OrientedRect r;
  r.centre = spot.position;
  r.axis = {std::cos(yaw), std::sin(yaw)};
  r.halfLength = r.halfWidth = side / 2;
  return r;
}

}  // namespace bsvr::building
