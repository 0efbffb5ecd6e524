#include "bsvr/mapping/rgbd/FloorDetector.h"

#include <Eigen/Dense>
#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace bsvr::mapping {
namespace {

struct Plane {
  glm::dvec3 normal{0.0};  // unit, towards the camera
  double distance = 0.0;   // camera (origin) height above the plane
  double signedDistance(const glm::dvec3& p) const { return glm::dot(normal, p) + distance; }
};

// Total least squares (centroid + smallest principal axis): the geometric fit, unlike the algebraic
// a x + b y + c z = 1 form, which weights residuals by 1/distance.
bool fitPlane(const std::vector<glm::dvec3>& pts, const std::vector<int>& idx, Plane& out) {
  if (idx.size() < 3) return false;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i : idx) c += Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z);
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : idx) {
    const Eigen::Vector3d d = Eigen::Vector3d(pts[i].x, pts[i].y, pts[i].z) - c;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return false;
  const Eigen::Vector3d n = eig.eigenvectors().col(0);  // eigenvalues ascending
  glm::dvec3 normal(n.x(), n.y(), n.z());
  const glm::dvec3 centroid(c.x(), c.y(), c.z());
  if (glm::dot(normal, centroid) > 0) normal = -normal;  // the camera is on the normal's side
  out.normal = glm::normalize(normal);
  out.distance = -glm::dot(out.normal, centroid);
  return std::isfinite(out.distance);
}

}  // namespace

core::Result<FloorPlane> detectFloor(const DepthFrame& frame, const FloorDetectorOptions& options) {
  constexpr std::string_view fn = "mapping::detectFloor()";
  std::vector<int> usable;
  usable.reserve(frame.usableCount);
  for (std::size_t i = 0; i < frame.usable.size(); ++i)
    if (frame.usable[i]) usable.push_back(static_cast<int>(i));
  const int need = std::max(3, options.minInliers);
  if (static_cast<int>(usable.size()) < need)
    return core::fail("{}: too few usable depth points ({}, need {}); no floor in view", fn, usable.size(), need);

  // The paper's "all the data": `samples` points drawn without replacement (partial Fisher-Yates).
  std::mt19937_64 rng(options.seed);
  const int s = std::min<int>(std::max(3, options.samples), static_cast<int>(usable.size()));
  std::vector<glm::dvec3> pts(s), normals(s);
  for (int i = 0; i < s; ++i) {
    std::uniform_int_distribution<std::size_t> pick(i, usable.size() - 1);
    std::swap(usable[i], usable[pick(rng)]);
    pts[i] = glm::dvec3(frame.points[usable[i]]);
    normals[i] = glm::dvec3(frame.normals[usable[i]]);
  }

  const glm::dvec3 up = glm::normalize(options.expectedUp);
  const double cosTilt = std::cos(options.maxTiltDegrees * std::numbers::pi / 180.0);
  std::uniform_int_distribution<int> pickSample(0, s - 1);
  int bestCount = -1, horizontal = 0;
  glm::dvec3 best(0.0);  // (a, b, c)
  for (int it = 0; it < options.iterations; ++it) {
    const int i0 = pickSample(rng);
    int i1 = pickSample(rng), i2 = pickSample(rng);
    if (i1 == i0 || i2 == i0 || i2 == i1) continue;
    const glm::dvec3 &p0 = pts[i0], &p1 = pts[i1], &p2 = pts[i2];
    // a x + b y + c z = 1 through p0, p1, p2 (Cramer's rule): w = (p1 x p2 + p2 x p0 + p0 x p1) / det.
    const double det = glm::dot(p0, glm::cross(p1, p2));
    const glm::dvec3 num = glm::cross(p1, p2) + glm::cross(p2, p0) + glm::cross(p0, p1);
    const double numLen = glm::length(num);
    // Collinear samples (num ~ 0) or a plane through the camera (det ~ 0) carry no floor.
    if (!(numLen > 1e-12) || !(std::abs(det) > 1e-9 * numLen)) continue;
    const glm::dvec3 w = num / det;
    const double wLen = glm::length(w);
    // The camera (origin) has a.x + b.y + c.z = 0 < 1, so it lies on the side of -w.
    if (glm::dot(-w / wLen, up) < cosTilt) continue;
    if (options.expectedHeight > 0 && std::abs(1.0 / wLen - options.expectedHeight) > options.maxHeightDifference)
      continue;
    ++horizontal;
    const double tol = options.inlierDistance * wLen;
    int count = 0;
    for (const glm::dvec3& p : pts) count += std::abs(glm::dot(w, p) - 1.0) < tol ? 1 : 0;
    if (count > bestCount) {
      bestCount = count;
      best = w;
    }
  }
  if (horizontal == 0) {
    const std::string height =
        options.expectedHeight > 0
            ? fmt::format(" and {} +- {} m below the camera", options.expectedHeight, options.maxHeightDifference)
            : std::string();
    return core::fail("{}: no plane within {} deg of the expected up direction{} among {} hypotheses; no floor in view",
                      fn, options.maxTiltDegrees, height, options.iterations);
  }
  const int minCount = std::max(need, static_cast<int>(std::ceil(options.minInlierShare * s)));
  if (bestCount < minCount)
    return core::fail("{}: the best horizontal plane has {} of {} samples within {} m (need {}); no floor in view", fn,
                      bestCount, s, options.inlierDistance, minCount);

  // Refit on the winner's inliers, then once more on the refit plane's inliers (the 3-point plane is
  // noisy, so its inlier band is slightly off). Points whose own normal disagrees with the plane's
  // (the foot of a wall, within inlierDistance of the floor) are left out of the refit: far from the
  // camera they would tilt the plane and bias the height by millimetres.
  Plane plane;
  plane.normal = -best / glm::length(best);
  plane.distance = 1.0 / glm::length(best);
  const double cosNormal =
      options.refitMaxNormalAngleDegrees > 0 ? std::cos(options.refitMaxNormalAngleDegrees * std::numbers::pi / 180.0)
                                             : -2.0;
  std::vector<int> inliers;
  for (int round = 0; round < 2; ++round) {
    inliers.clear();
    for (int i = 0; i < s; ++i)
      if (std::abs(plane.signedDistance(pts[i])) < options.inlierDistance &&
          glm::dot(normals[i], plane.normal) >= cosNormal)
        inliers.push_back(i);
    Plane refit;
    if (!fitPlane(pts, inliers, refit)) break;
    plane = refit;
  }
  inliers.clear();
  double sum2 = 0.0;
  for (int i = 0; i < s; ++i) {
    const double d = plane.signedDistance(pts[i]);
    if (std::abs(d) < options.inlierDistance && glm::dot(normals[i], plane.normal) >= cosNormal) {
      inliers.push_back(i);
      sum2 += d * d;
    }
  }
  if (static_cast<int>(inliers.size()) < minCount || glm::dot(plane.normal, up) < cosTilt)
    return core::fail("{}: the refit floor plane has {} inliers of {} and is {:.1f} deg from the expected up; no floor",
                      fn, inliers.size(), s,
                      std::acos(std::clamp(glm::dot(plane.normal, up), -1.0, 1.0)) * 180.0 / std::numbers::pi);

  FloorPlane out;
  out.normal = plane.normal;
  out.distance = plane.distance;
  out.inliers = static_cast<int>(inliers.size());
  out.samples = s;
  out.rmsDistance = std::sqrt(sum2 / static_cast<double>(inliers.size()));

  // Level frame: z = floor normal, x = the optical axis projected onto the floor (keeps the heading),
  // y = z x x. Looking straight down, the image's up (-y) takes the optical axis's place.
  const glm::dvec3 zL = out.normal;
  glm::dvec3 fwd = glm::dvec3(0, 0, 1) - zL.z * zL;
  if (glm::length(fwd) < 1e-6) fwd = glm::dvec3(0, -1, 0) - (-zL.y) * zL;
  const glm::dvec3 xL = glm::normalize(fwd);
  const glm::dvec3 yL = glm::cross(zL, xL);
  const glm::dmat3 levelToCamera(xL, yL, zL);  // columns: level axes in the camera frame
  out.cameraToLevel = core::Pose(glm::quat_cast(glm::transpose(levelToCamera)), glm::dvec3(0, 0, out.distance));
  // The camera body frame (x = optical axis, y = left, z = up) in the level frame is
  // Rz(0) Ry(pitch) Rx(roll): pitch > 0 looks down, roll > 0 lowers the image's right side.
  out.pitch = -std::asin(std::clamp(zL.z, -1.0, 1.0));
  out.roll = std::atan2(-zL.x, -zL.y);
  return out;
}

}  // namespace bsvr::mapping
