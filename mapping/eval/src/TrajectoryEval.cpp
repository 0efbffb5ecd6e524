#include "bsvr/mapping/eval/TrajectoryEval.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace bsvr::mapping {
namespace {

struct Sorted {
  std::vector<io::TumPose> poses;    // by increasing timestamp
  std::vector<std::size_t> original;  // index in the caller's vector
  std::vector<double> times;
};

bool finitePose(const io::TumPose& p) {
  const auto& t = p.pose.translation();
  const auto& q = p.pose.rotation();
  return std::isfinite(p.timestamp) && std::isfinite(t.x) && std::isfinite(t.y) && std::isfinite(t.z) &&
         std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}

// Trajectories are maps from time to pose (the scripts read them into dicts), so order is by time; a
// repeated timestamp would make the association depend on file order, hence an error.
core::Result<Sorted> prepare(const std::vector<io::TumPose>& traj, const char* fn, const char* name) {
  if (traj.empty()) return core::fail("{}: {} trajectory is empty", fn, name);
  for (std::size_t i = 0; i < traj.size(); ++i)
    if (!finitePose(traj[i]))
      return core::fail("{}: {} trajectory: pose {} (timestamp {}) has a non-finite value", fn, name, i,
                        traj[i].timestamp);
  Sorted s;
  s.original.resize(traj.size());
  std::iota(s.original.begin(), s.original.end(), std::size_t{0});
  std::stable_sort(s.original.begin(), s.original.end(),
                   [&](std::size_t a, std::size_t b) { return traj[a].timestamp < traj[b].timestamp; });
  for (std::size_t k = 0; k < traj.size(); ++k) {
    const std::size_t i = s.original[k];
    if (k > 0 && traj[i].timestamp == s.times.back())
      return core::fail("{}: {} trajectory: poses {} and {} share timestamp {:.6f}", fn, name, s.original[k - 1], i,
                        traj[i].timestamp);
    s.poses.push_back(traj[i]);
    s.times.push_back(traj[i].timestamp);
  }
  return s;
}

// evaluate_rpe.py's find_closest_index: the index of the element of sorted L closest to t.
std::size_t closestIndex(const std::vector<double>& L, double t) {
  const auto it = std::lower_bound(L.begin(), L.end(), t);
  if (it == L.begin()) return 0;
  if (it == L.end()) return L.size() - 1;
  const std::size_t hi = static_cast<std::size_t>(it - L.begin());
  return (t - L[hi - 1] <= L[hi] - t) ? hi - 1 : hi;
}

double medianInterval(const std::vector<double>& times) {
  std::vector<double> d;
  for (std::size_t i = 1; i < times.size(); ++i) d.push_back(times[i] - times[i - 1]);
  return computeErrorStats(std::move(d)).median;
}

std::string range(const std::vector<double>& times) {
  return fmt::format("{:.6f}..{:.6f} s, {} poses", times.front(), times.back(), times.size());
}

double rotationAngle(const glm::dquat& q) {
  // 2 atan2(|v|, |w|) equals the script's arccos((trace R - 1) / 2) and keeps precision near zero.
  return 2.0 * std::atan2(std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z), std::abs(q.w));
}

nlohmann::ordered_json statsJson(const ErrorStats& s, const char* unit) {
  return {{"count", s.count}, {"rmse", s.rmse},     {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},       {"max", s.max},   {"unit", unit}};
}

}  // namespace

ErrorStats computeErrorStats(std::vector<double> errors) {
  ErrorStats s;
  s.count = errors.size();
  if (errors.empty()) return s;
  double sum = 0.0, sum2 = 0.0;
  for (double e : errors) {
    sum += e;
    sum2 += e * e;
  }
  const double n = static_cast<double>(errors.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::sort(errors.begin(), errors.end());
  s.min = errors.front();
  s.max = errors.back();
  const std::size_t m = errors.size() / 2;
  s.median = errors.size() % 2 ? errors[m] : 0.5 * (errors[m - 1] + errors[m]);
  return s;
}

core::Result<AteResult> evaluateAte(const std::vector<io::TumPose>& estimated,
                                    const std::vector<io::TumPose>& groundTruth, const TrajectoryEvalOptions& options) {
  constexpr const char* fn = "mapping::evaluateAte()";
  auto est = prepare(estimated, fn, "estimated");
  if (!est) return est.error();
  auto gt = prepare(groundTruth, fn, "ground-truth");
  if (!gt) return gt.error();
  if (!(options.maxDifference > 0.0) || !std::isfinite(options.offset))
    return core::fail("{}: maxDifference {} must be > 0 and offset {} finite", fn, options.maxDifference, options.offset);

  // Pairs of (estimated sorted index, ground-truth pose, ground-truth sorted index).
  struct Pair {
    std::size_t e;
    core::Pose g;
    std::size_t gi;
  };
  std::vector<Pair> pairs;
  if (options.association == GroundTruthAssociation::Nearest) {
    // evaluate_ate.py: associate(first = ground truth, second = estimate, offset added to the second).
    for (const auto& [gi, ei] : io::associate(gt->times, est->times, options.maxDifference, options.offset))
      pairs.push_back({ei, gt->poses[gi].pose, gi});
  } else {
    const double maxGap = gt->times.size() > 1 ? 2.0 * medianInterval(gt->times) : 0.0;
    const auto& T = gt->times;
    for (std::size_t e = 0; e < est->times.size(); ++e) {
      const double t = est->times[e] + options.offset;
      const auto hi = static_cast<std::size_t>(std::upper_bound(T.begin(), T.end(), t) - T.begin());
      if (hi > 0 && hi < T.size() && T[hi] - T[hi - 1] <= maxGap) {
        const double s = (t - T[hi - 1]) / (T[hi] - T[hi - 1]);
        pairs.push_back({e, core::Pose::interpolate(gt->poses[hi - 1].pose, gt->poses[hi].pose, s), hi - 1});
        continue;
      }
      const std::size_t k = closestIndex(T, t);
      if (std::abs(T[k] - t) < options.maxDifference) pairs.push_back({e, gt->poses[k].pose, k});
    }
  }
  if (pairs.size() < 3)
    return core::fail(
        "{}: {} pose pair(s) associated within {} s (offset {} s); need at least 3: estimated {}, ground truth {}", fn,
        pairs.size(), options.maxDifference, options.offset, range(est->times), range(gt->times));

  const auto n = static_cast<Eigen::Index>(pairs.size());
  Eigen::Matrix3Xd src(3, n), dst(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& p = est->poses[pairs[k].e].pose.translation();
    const auto& q = pairs[k].g.translation();
    src.col(k) << p.x, p.y, p.z;
    dst.col(k) << q.x, q.y, q.z;
  }

  AteResult r;
  r.pairs = pairs.size();
  for (const auto& p : pairs) r.matches.emplace_back(est->original[p.e], gt->original[p.gi]);
  r.aligned = options.align;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;
  if (options.align) {
    if (options.withScale) {
      const double spread = (src.colwise() - src.rowwise().mean()).squaredNorm() / static_cast<double>(n);
      if (!(spread > 1e-18))
        return core::fail("{}: the {} associated estimated positions all coincide; the scale of a 7-DOF alignment is "
                          "undefined (align without scale)",
                          fn, pairs.size());
    }
    const Eigen::Matrix4d T = Eigen::umeyama(src, dst, options.withScale);
    scale = options.withScale ? T.block<3, 1>(0, 0).norm() : 1.0;
    R = T.block<3, 3>(0, 0) / scale;
    t = T.block<3, 1>(0, 3);
    if (!T.allFinite() || !(scale > 0.0))
      return core::fail("{}: the alignment of {} pairs is not finite", fn, pairs.size());
  }
  const Eigen::Quaterniond q(R);
  r.alignment = core::Pose(glm::dquat(q.w(), q.x(), q.y(), q.z()), glm::dvec3(t.x(), t.y(), t.z()));
  r.scale = scale;
  r.errors.resize(pairs.size());
  for (Eigen::Index k = 0; k < n; ++k) r.errors[k] = (scale * R * src.col(k) + t - dst.col(k)).norm();
  r.translation = computeErrorStats(r.errors);
  if (options.reportUnaligned) {
    std::vector<double> raw(pairs.size());
    for (Eigen::Index k = 0; k < n; ++k) raw[k] = (src.col(k) - dst.col(k)).norm();
    r.hasUnaligned = true;
    r.unaligned = computeErrorStats(std::move(raw));
  }
  return r;
}

core::Result<RpeResult> evaluateRpe(const std::vector<io::TumPose>& estimated,
                                    const std::vector<io::TumPose>& groundTruth, const TrajectoryEvalOptions& options) {
  constexpr const char* fn = "mapping::evaluateRpe()";
  auto est = prepare(estimated, fn, "estimated");
  if (!est) return est.error();
  auto gt = prepare(groundTruth, fn, "ground-truth");
  if (!gt) return gt.error();
  if (!(options.rpeDelta > 0.0) || !std::isfinite(options.rpeDelta))
    return core::fail("{}: delta {} must be a positive number", fn, options.rpeDelta);
  if (gt->times.size() < 2) return core::fail("{}: ground truth has {} pose; need at least 2", fn, gt->times.size());

  const std::size_t n = est->times.size();
  std::vector<double> index(n);
  if (options.rpeDeltaUnit == RpeDeltaUnit::Seconds) index = est->times;
  else std::iota(index.begin(), index.end(), 0.0);

  const double maxTimeDiff = 2.0 * medianInterval(gt->times);
  std::vector<double> trans, rot;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = closestIndex(index, index[i] + options.rpeDelta);
    if (j == n - 1) continue;  // as the script: a j at the last pose is dropped
    const double te0 = est->times[i] + options.offset, te1 = est->times[j] + options.offset;
    const std::size_t g0 = closestIndex(gt->times, te0), g1 = closestIndex(gt->times, te1);
    if (std::abs(gt->times[g0] - te0) > maxTimeDiff || std::abs(gt->times[g1] - te1) > maxTimeDiff) continue;
    const core::Pose relEst = est->poses[i].pose.inverse() * est->poses[j].pose;
    const core::Pose relGt = gt->poses[g0].pose.inverse() * gt->poses[g1].pose;
    const core::Pose err = relEst * relGt.inverse();
    trans.push_back(glm::length(err.translation()));
    rot.push_back(rotationAngle(err.rotation()) * 180.0 / std::numbers::pi);
  }
  if (trans.empty())
    return core::fail("{}: no pose pair {} {} apart with ground truth within {:.4f} s of both ends: estimated {}, "
                      "ground truth {} (try a smaller delta or check the offset)",
                      fn, options.rpeDelta, options.rpeDeltaUnit == RpeDeltaUnit::Seconds ? "s" : "frame(s)",
                      maxTimeDiff, range(est->times), range(gt->times));
  RpeResult r;
  r.pairs = trans.size();
  r.delta = options.rpeDelta;
  r.unit = options.rpeDeltaUnit;
  r.translation = computeErrorStats(std::move(trans));
  r.rotationDeg = computeErrorStats(std::move(rot));
  return r;
}

core::Result<TrajectoryEvalResult> evaluateTrajectoryFiles(const std::filesystem::path& estimated,
                                                           const std::filesystem::path& groundTruth,
                                                           const TrajectoryEvalOptions& options) {
  auto est = io::readTumTrajectory(estimated);
  if (!est) return est.error();
  auto gt = io::readTumTrajectory(groundTruth);
  if (!gt) return gt.error();
  TrajectoryEvalResult r;
  r.estimatedPath = estimated;
  r.groundTruthPath = groundTruth;
  r.estimatedPoses = est->size();
  r.groundTruthPoses = gt->size();
  r.options = options;
  auto ate = evaluateAte(*est, *gt, options);
  if (!ate)
    return core::fail("mapping::evaluateTrajectoryFiles(): {} against {}: {}", estimated.string(), groundTruth.string(),
                      ate.message());
  auto rpe = evaluateRpe(*est, *gt, options);
  if (!rpe)
    return core::fail("mapping::evaluateTrajectoryFiles(): {} against {}: {}", estimated.string(), groundTruth.string(),
                      rpe.message());
  r.ate = std::move(*ate);
  r.rpe = std::move(*rpe);
  return r;
}

std::string toJson(const TrajectoryEvalResult& r, int indent) {
  using json = nlohmann::ordered_json;
  const auto& o = r.options;
  const char* unit = o.rpeDeltaUnit == RpeDeltaUnit::Seconds ? "s" : "f";
  json j;
  j["estimated"] = r.estimatedPath.string();
  j["ground_truth"] = r.groundTruthPath.string();
  j["estimated_poses"] = r.estimatedPoses;
  j["ground_truth_poses"] = r.groundTruthPoses;
  j["options"] = {{"max_difference", o.maxDifference},
                  {"offset", o.offset},
                  {"association", o.association == GroundTruthAssociation::Nearest ? "nearest" : "interpolate"},
                  {"align", o.align},
                  {"scale", o.withScale},
                  {"delta", o.rpeDelta},
                  {"delta_unit", unit}};
  const auto& a = r.ate;
  const auto& t = a.alignment.translation();
  const auto& q = a.alignment.rotation();
  json ate = {{"pairs", a.pairs},
              {"aligned", a.aligned},
              {"scale", a.scale},
              {"alignment", {{"translation", {t.x, t.y, t.z}}, {"rotation_xyzw", {q.x, q.y, q.z, q.w}}}},
              {"translational_error", statsJson(a.translation, "m")}};
  if (a.hasUnaligned) ate["unaligned_translational_error"] = statsJson(a.unaligned, "m");
  j["ate"] = std::move(ate);
  j["rpe"] = {{"pairs", r.rpe.pairs},
              {"delta", r.rpe.delta},
              {"delta_unit", unit},
              {"translational_error", statsJson(r.rpe.translation, "m")},
              {"rotational_error", statsJson(r.rpe.rotationDeg, "deg")}};
  return j.dump(indent);
}

}  // namespace bsvr::mapping
