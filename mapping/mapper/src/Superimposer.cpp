#include "bsvr/mapping/mapper/Superimposer.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>

#include "bsvr/core/Assert.h"

namespace bsvr::mapping {

namespace {
constexpr std::string_view kFn = "mapping::Superimposer::add()";

// A keyframe: its pose, its features with world points, and a thinned world-frame cloud with
// normals in a k-d tree for the P_s nearest-point queries.
struct Keyframe {
  std::size_t frameIndex = 0;
  core::Pose worldFromCamera;
  std::vector<Feature> features;
  std::vector<Eigen::Vector3f> featureWorld;
  std::vector<Eigen::Vector3f> points, normals;  // world frame

  struct Cloud {
    const std::vector<Eigen::Vector3f>* pts = nullptr;
    std::size_t kdtree_get_point_count() const { return pts->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
    template <class B>
    bool kdtree_get_bbox(B&) const { return false; }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, std::uint32_t>;
  Cloud cloud;
  std::unique_ptr<Tree> tree;

  void build() {
    cloud.pts = &points;
    tree = std::make_unique<Tree>(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(12));
    tree->buildIndex();
  }
};

// nanoflann result set for the nearest point closer than a bound: the same point as a 1-NN search
// (strict "closer than", so the first one found wins a tie, as in KNNResultSet), but a tight bound
// prunes most of the tree. The bound is the distance cut-off, or the distance to the previous
// iteration's nearest point when that is smaller (the pose moved little, so it is still close).
struct BoundedNearest {
  float bound;
  std::uint32_t index = 0;
  bool found = false;
  explicit BoundedNearest(float b) : bound(b) {}
  std::size_t size() const { return found ? 1 : 0; }
  bool full() const { return true; }
  bool addPoint(float d2, std::uint32_t i) {
    if (d2 < bound) {
      bound = d2;
      index = i;
      found = true;
    }
    return true;
  }
  float worstDist() const { return bound; }
};

Eigen::Isometry3d toEigen(const core::Pose& p) {
  const glm::dquat& q = p.rotation();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(q.w, q.x, q.y, q.z).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.translation().x, p.translation().y, p.translation().z);
  return t;
}

core::Pose toPose(const Eigen::Isometry3d& t) {
  Eigen::Quaterniond q(t.linear());
  q.normalize();
  return core::Pose(glm::dquat(q.w(), q.x(), q.y(), q.z()),
                    glm::dvec3(t.translation().x(), t.translation().y(), t.translation().z()));
}

Eigen::Vector3f toEigen(const glm::vec3& v) { return {v.x, v.y, v.z}; }

// Planar part (x, y, yaw) of a pose, as a pose.
core::Pose planarPart(const core::Pose& p) {
  return core::Pose::fromXYYaw(p.translation().x, p.translation().y, p.yaw());
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Left increment exp(delta) * T, delta = (omega, v); the rotation is about the world origin.
Eigen::Isometry3d applyIncrement(const Eigen::Matrix<double, 6, 1>& delta, const Eigen::Isometry3d& t) {
  Eigen::Isometry3d inc = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = delta.head<3>();
  const double angle = w.norm();
  if (angle > 1e-12) inc.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  inc.translation() = delta.tail<3>();
  return inc * t;
}

double huberWeight(double r, double delta) {
  const double a = std::abs(r);
  return a <= delta ? 1.0 : delta / a;
}

}  // namespace

struct Superimposer::Impl {
  SuperimposeOptions options;
  std::shared_ptr<const LikelihoodField> grid;
  std::deque<Keyframe> window;
  std::optional<core::Pose> previous, last;

  void makeKeyframe(std::size_t index, const DepthFrame& depth, const std::vector<Feature>& features,
                    const core::Pose& pose) {
    Keyframe k;
    k.frameIndex = index;
    k.worldFromCamera = pose;
    k.features = features;
    const Eigen::Isometry3d t = toEigen(pose);
    const Eigen::Matrix3f r = t.linear().cast<float>();
    const Eigen::Vector3f tr = t.translation().cast<float>();
    k.featureWorld.reserve(features.size());
    for (const Feature& f : features) k.featureWorld.push_back(r * toEigen(f.point) + tr);
    const int stride = std::max(1, options.keyframeStride);
    for (int y = 0; y < depth.height; y += stride)
      for (int x = 0; x < depth.width; x += stride) {
        const std::size_t i = depth.index(x, y);
        if (!depth.usable[i]) continue;
        k.points.push_back(r * toEigen(depth.points[i]) + tr);
        k.normals.push_back(r * toEigen(depth.normals[i]));
      }
    // The tree refers to the keyframe's own members: build it where the keyframe will stay (a
    // deque never moves its elements on push_back / pop_front).
    window.push_back(std::move(k));
    window.back().build();
    while (static_cast<int>(window.size()) > std::max(1, options.window)) window.pop_front();
  }

  bool farFromLastKeyframe(const core::Pose& pose) const {
    if (window.empty()) return true;
    const core::Pose& k = window.back().worldFromCamera;
    return core::Pose::translationDistance(k, pose) >= options.keyframeDistance ||
           core::Pose::rotationAngle(k, pose) >= glm::radians(options.keyframeAngleDegrees);
  }
};

Superimposer::Superimposer(const SuperimposeOptions& options, std::shared_ptr<const LikelihoodField> grid)
    : m_impl(std::make_unique<Impl>()) {
  m_impl->options = options;
  m_impl->grid = std::move(grid);
}
Superimposer::~Superimposer() = default;
Superimposer::Superimposer(Superimposer&&) noexcept = default;
Superimposer& Superimposer::operator=(Superimposer&&) noexcept = default;

const SuperimposeOptions& Superimposer::options() const { return m_impl->options; }
std::optional<core::Pose> Superimposer::previousPose() const { return m_impl->previous; }
std::optional<core::Pose> Superimposer::lastPose() const { return m_impl->last; }
void Superimposer::setHistory(const std::optional<core::Pose>& previous, const std::optional<core::Pose>& last) {
  m_impl->previous = previous;
  m_impl->last = last;
}
std::vector<std::size_t> Superimposer::keyframeIndices() const {
  std::vector<std::size_t> out;
  for (const Keyframe& k : m_impl->window) out.push_back(k.frameIndex);
  return out;
}

void Superimposer::addKeyframe(std::size_t frameIndex, const DepthFrame& depth, const std::vector<Feature>& features,
                               const core::Pose& worldFromCamera) {
  m_impl->makeKeyframe(frameIndex, depth, features, worldFromCamera);
}

core::Result<SuperimposeResult> Superimposer::add(std::size_t frameIndex, const DepthFrame& depth,
                                                  const std::vector<Feature>& features,
                                                  const std::optional<core::Pose>& prior,
                                                  const std::optional<FloorPlane>& floor, bool solveTilt) {
  Impl& s = *m_impl;
  const SuperimposeOptions& o = s.options;
  BSVR_ASSERT(depth.points.size() == static_cast<std::size_t>(depth.width) * depth.height,
              "mapping::Superimposer::add(): depth frame arrays do not match its size");
  const bool robot = o.mode == SuperimposeMode::Robot;
  SuperimposeResult result;

  // Constant-velocity prediction, used when there is no odometry.
  std::optional<core::Pose> predicted;
  if (s.last) predicted = s.previous ? *s.last * (s.previous->inverse() * *s.last) : *s.last;

  if (s.window.empty()) {  // the first frame defines where the map starts
    result.worldFromCamera = prior ? *prior : core::Pose::identity();
    if (robot && floor && prior) {
      const core::Pose level = floor->cameraToLevel;
      result.worldFromCamera = planarPart(*prior * level.inverse()) * level;
    }
    result.initialGuess = result.worldFromCamera;
    result.guessSource = "first frame";
    result.keyframe = true;
    s.makeKeyframe(frameIndex, depth, features, result.worldFromCamera);
    s.previous = s.last;
    s.last = result.worldFromCamera;
    return result;
  }

  // --- F_s: matches to every keyframe of the window, pooled, RANSAC on a rigid model ---
  struct Match {
    Eigen::Vector3d current, world;
    std::size_t keyframe;
  };
  std::vector<Match> matches;
  for (std::size_t k = 0; k < s.window.size(); ++k) {
    const Keyframe& kf = s.window[k];
    for (const auto& [a, b] : matchFeatures(features, kf.features, o.features))
      matches.push_back({toEigen(features[a].point).cast<double>(), kf.featureWorld[b].cast<double>(), k});
  }
  result.featureMatches = static_cast<int>(matches.size());
  std::vector<char> inlier(matches.size(), 0);
  std::optional<Eigen::Isometry3d> ransacPose;
  if (matches.size() >= 3) {
    std::mt19937_64 rng(0x5eed0000ULL + frameIndex);  // deterministic per frame (resume gives the same map)
    std::uniform_int_distribution<std::size_t> pick(0, matches.size() - 1);
    int bestCount = 0;
    Eigen::Matrix4d best = Eigen::Matrix4d::Identity();
    const double thr2 = o.ransacThreshold * o.ransacThreshold;
    for (int it = 0; it < o.ransacIterations; ++it) {
      std::size_t i0 = pick(rng), i1 = pick(rng), i2 = pick(rng);
      if (i0 == i1 || i1 == i2 || i0 == i2) continue;
      Eigen::Matrix3d src, dst;
      src << matches[i0].current, matches[i1].current, matches[i2].current;
      dst << matches[i0].world, matches[i1].world, matches[i2].world;
      // Degenerate (nearly collinear) samples give no rotation.
      if ((src.col(1) - src.col(0)).cross(src.col(2) - src.col(0)).norm() < 1e-4) continue;
      const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
      int count = 0;
      for (const Match& mt : matches)
        if ((m.topLeftCorner<3, 3>() * mt.current + m.topRightCorner<3, 1>() - mt.world).squaredNorm() < thr2) ++count;
      if (count > bestCount) {
        bestCount = count;
        best = m;
      }
    }
    if (bestCount >= o.minFeatureInliers) {
      // Refit on all inliers.
      Eigen::Matrix3Xd src(3, bestCount), dst(3, bestCount);
      int c = 0;
      for (std::size_t i = 0; i < matches.size(); ++i)
        if ((best.topLeftCorner<3, 3>() * matches[i].current + best.topRightCorner<3, 1>() - matches[i].world)
                .squaredNorm() < thr2) {
          inlier[i] = 1;
          src.col(c) = matches[i].current;
          dst.col(c) = matches[i].world;
          ++c;
        }
      Eigen::Isometry3d t;
      t.matrix() = Eigen::umeyama(src, dst, false);
      ransacPose = t;
      result.featureInliers = bestCount;
    }
  }

  // Targets: the keyframes with the most inlier matches, else the latest keyframe.
  std::vector<int> perKeyframe(s.window.size(), 0);
  for (std::size_t i = 0; i < matches.size(); ++i)
    if (inlier[i]) ++perKeyframe[matches[i].keyframe];
  std::vector<std::size_t> order(s.window.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return perKeyframe[a] > perKeyframe[b]; });
  std::vector<std::size_t> targets;
  for (std::size_t i : order)
    if (perKeyframe[i] >= o.minFeatureInliers && static_cast<int>(targets.size()) < o.targets) targets.push_back(i);
  if (targets.empty()) targets.push_back(s.window.size() - 1);
  for (std::size_t t : targets) result.targets.push_back(s.window[t].frameIndex);

  // --- initial guess ---
  Eigen::Isometry3d guess;
  if (prior) {
    guess = toEigen(*prior);
    result.guessSource = "odometry";
  } else if (ransacPose) {
    guess = *ransacPose;
    result.guessSource = "features";
  } else {
    guess = toEigen(*predicted);
    result.guessSource = "constant velocity";
  }
  // Robot mode: z, pitch, roll from the floor (else from the guess itself); only x, y, yaw move.
  if (robot) {
    const core::Pose g = toPose(guess);
    const core::Pose level = floor ? floor->cameraToLevel : planarPart(g).inverse() * g;
    guess = toEigen(planarPart(g * level.inverse()) * level);
  }
  result.initialGuess = toPose(guess);

  // --- the current frame's samples: P_s (quarter sample, thinned) and M_s candidates ---
  std::vector<Eigen::Vector3d> pSample, pNormal, mSample;
  {
    std::vector<std::size_t> quarter;
    for (int y = 0; y < depth.height; y += 2)
      for (int x = 0; x < depth.width; x += 2)
        if (depth.usable[depth.index(x, y)]) quarter.push_back(depth.index(x, y));
    const std::size_t budget = static_cast<std::size_t>(std::max(1, o.pointBudget));
    const double step = quarter.size() > budget ? static_cast<double>(quarter.size()) / budget : 1.0;
    for (double f = 0.0; f < static_cast<double>(quarter.size()); f += step) {
      const std::size_t i = quarter[static_cast<std::size_t>(f)];
      pSample.push_back(toEigen(depth.points[i]).cast<double>());
      pNormal.push_back(toEigen(depth.normals[i]).cast<double>());
    }
    if (s.grid) {
      // Around the laser height at the guess (the height barely changes while solving).
      std::vector<std::size_t> band;
      const Eigen::Matrix3d r = guess.linear();
      const Eigen::Vector3d t = guess.translation();
      for (std::size_t i = 0; i < depth.points.size(); ++i) {
        if (!depth.usable[i]) continue;
        const double z = (r * toEigen(depth.points[i]).cast<double>() + t).z();
        if (std::abs(z - o.laserHeight) < o.laserBand) band.push_back(i);
      }
      const std::size_t mBudget = static_cast<std::size_t>(std::max(1, o.mapBudget));
      const double mStep = band.size() > mBudget ? static_cast<double>(band.size()) / mBudget : 1.0;
      for (double f = 0.0; f < static_cast<double>(band.size()); f += mStep)
        mSample.push_back(toEigen(depth.points[band[static_cast<std::size_t>(f)]]).cast<double>());
    }
  }

  // A failed frame leaves the map alone; the motion model coasts on the guess.
  auto coast = [&]() {
    s.previous = s.last;
    s.last = toPose(guess);
  };

  // --- Gauss-Newton over the three terms, correspondences re-found every iteration ---
  // The solved directions as columns of a 6 x n basis of the increment (omega, v): hand-held all six;
  // robot mode yaw about the world z and x, y, plus (solveTilt) the camera's tilt — a rotation about
  // its own x axis a through its centre t, i.e. omega = a, v = t x a — recomputed at every iterate.
  const bool tilt = robot && solveTilt;
  const int n = robot ? (tilt ? 4 : 3) : 6;
  auto basisAt = [&](const Eigen::Isometry3d& at) {
    Eigen::Matrix<double, 6, Eigen::Dynamic> b = Eigen::Matrix<double, 6, Eigen::Dynamic>::Zero(6, n);
    if (!robot) {
      b.setIdentity();
      return b;
    }
    b(2, 0) = 1.0;
    b(3, 1) = 1.0;
    b(4, 2) = 1.0;
    if (tilt) {
      const Eigen::Vector3d a = at.linear().col(0), t = at.translation();
      b.block<3, 1>(0, 3) = a;
      b.block<3, 1>(3, 3) = t.cross(a);
    }
    return b;
  };
  const double tiltLever = o.priorSigmaXY / glm::radians(o.priorSigmaTiltDegrees);
  const double cosNormal = std::cos(glm::radians(o.maxNormalAngleDegrees));
  bool tooFew = false;  // set when a solve fails for lack of correspondences
  // One Gauss-Newton solve from `start`; `res` receives the counts and residuals, `out` the pose.
  auto solveFrom = [&](const Eigen::Isometry3d& start, SuperimposeResult& res,
                       Eigen::Isometry3d& out) -> std::optional<core::Error> {
  Eigen::Isometry3d pose = start;
  // Per P_s sample: the target (index into `targets`) and point of its last nearest neighbour.
  std::vector<int> prevTarget(pSample.size(), -1);
  std::vector<std::uint32_t> prevIndex(pSample.size(), 0);
  // Two phases: the wide P_s cut-off until the pose settles (or half the iterations), then the
  // tight one until it settles again; only the second phase can end the loop, so every frame's
  // result comes from the tight cut-off.
  bool fine = false;
  for (int it = 0; it < o.maxIterations; ++it) {
    res.iterations = it + 1;
    const Eigen::Matrix3d r = pose.linear();
    const Eigen::Vector3d t = pose.translation();
    const Eigen::Matrix<double, 6, Eigen::Dynamic> basis = basisAt(pose);
    // Normal equations in all six coordinates (fixed size: no allocation per row), reduced to the
    // solved ones below.
    Eigen::Matrix<double, 6, 6> h6 = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g6 = Eigen::Matrix<double, 6, 1>::Zero();
    auto accumulate = [&](const Eigen::Matrix<double, 1, 6>& j6, double residual, double weight) {
      const Eigen::Matrix<double, 6, 1> wj = weight * j6.transpose();
      h6.noalias() += wj * j6;
      g6.noalias() += wj * residual;
    };
    double sumF = 0, sumM = 0, sumP = 0;
    int nF = 0, nM = 0, nP = 0;
    std::optional<double> tiltPrior;  // the tilt prior's residual, when there is one

    // F_s (the inliers), point-to-point, three rows each.
    struct FRes {
      Eigen::Vector3d pw, r;
    };
    std::vector<FRes> fRes;
    for (std::size_t i = 0; i < matches.size(); ++i) {
      if (!inlier[i]) continue;
      const Eigen::Vector3d pw = r * matches[i].current + t;
      fRes.push_back({pw, pw - matches[i].world});
    }
    // M_s: distance to the nearest occupied cell at the point's xy.
    struct MRes {
      Eigen::Vector3d pw;
      double d;
      Eigen::Vector2d grad;
    };
    std::vector<MRes> mRes;
    const double halfCell = s.grid ? 0.5 * s.grid->grid().resolution() : 0.0;
    if (s.grid)
      for (const Eigen::Vector3d& p : mSample) {
        const Eigen::Vector3d pw = r * p + t;
        glm::dvec2 grad;
        // Distance to the occupied cell as a square, not to its centre: a wall surface lies
        // anywhere inside its cells, so a point within half a cell of a wall cell's centre is on
        // the wall (zero error) — measuring to centres would pull every point half a cell into
        // the walls (2.5 cm on a 5 cm grid) and bias the map against the grid.
        const double d = s.grid->interpolatedDistance({pw.x(), pw.y()}, &grad) - halfCell;
        if (d < o.maxMapDistance) mRes.push_back({pw, std::max(0.0, d), {grad.x, grad.y}});
      }
    // P_s: nearest target point, point-to-plane.
    const double maxP = fine ? o.finalMaxPointDistance : o.maxPointDistance;
    struct PRes {
      Eigen::Vector3d pw, nq;
      double r;
    };
    std::vector<PRes> pRes;
    const float maxP2 = static_cast<float>(maxP * maxP);
    for (std::size_t si = 0; si < pSample.size(); ++si) {
      const Eigen::Vector3d pw = r * pSample[si] + t;
      const Eigen::Vector3d nw = r * pNormal[si];
      const float q[3] = {static_cast<float>(pw.x()), static_cast<float>(pw.y()), static_cast<float>(pw.z())};
      float bound = maxP2;
      if (prevTarget[si] >= 0) {
        // The previous nearest point bounds the search (with a margin for rounding: it must be found again).
        const Eigen::Vector3f& pp = s.window[targets[static_cast<std::size_t>(prevTarget[si])]].points[prevIndex[si]];
        const float d0 = q[0] - pp.x(), d1 = q[1] - pp.y(), d2 = q[2] - pp.z();
        bound = std::min(maxP2, (d0 * d0 + d1 * d1 + d2 * d2) * (1.0f + 1e-5f) + 1e-12f);
      }
      int bestT = -1;
      std::uint32_t bestI = 0;
      for (std::size_t ti = 0; ti < targets.size(); ++ti) {
        BoundedNearest rs(bound);
        s.window[targets[ti]].tree->findNeighbors(rs, q, nanoflann::SearchParams(10));
        if (rs.found) {
          bound = rs.bound;
          bestT = static_cast<int>(ti);
          bestI = rs.index;
        }
      }
      prevTarget[si] = bestT;
      prevIndex[si] = bestI;
      if (bestT < 0) continue;
      const Keyframe* bestK = &s.window[targets[static_cast<std::size_t>(bestT)]];
      const Eigen::Vector3d nq = bestK->normals[bestI].cast<double>();
      // Normals must agree: a thin wall's other side, or an edge's other face, is not this surface.
      if (nw.dot(nq) < cosNormal) continue;
      pRes.push_back({pw, nq, nq.dot(pw - bestK->points[bestI].cast<double>())});
    }

    res.featureInliers = static_cast<int>(fRes.size());
    res.mapPairs = static_cast<int>(mRes.size());
    res.pointPairs = static_cast<int>(pRes.size());
    // Each term is a mean, so a handful of feature inliers (motion blur, a fast turn: often a wrong
    // RANSAC consensus) would pull as hard as a thousand: below weakFeatureInliers the feature term
    // weighs in proportion to its inliers.
    const double featureTrust =
        std::min(1.0, static_cast<double>(fRes.size()) / std::max(1, o.weakFeatureInliers));
    const double wF = fRes.empty() ? 0.0 : featureTrust * o.featureWeight / (3.0 * fRes.size());
    const double wM = mRes.empty() ? 0.0 : o.mapWeight / mRes.size();
    const double wP = pRes.empty() ? 0.0 : o.pointWeight / pRes.size();
    for (const FRes& f : fRes) {
      Eigen::Matrix<double, 3, 6> j;
      j.leftCols<3>() = -skew(f.pw);
      j.rightCols<3>() = Eigen::Matrix3d::Identity();
      const double hw = huberWeight(f.r.norm(), o.huber);
      for (int row = 0; row < 3; ++row) accumulate(j.row(row), f.r(row), wF * hw);
      sumF += f.r.squaredNorm();
      ++nF;
    }
    for (const MRes& m : mRes) {
      if (m.d <= 0.0) continue;  // on a wall cell: no error, no pull
      Eigen::Matrix<double, 3, 6> dp;
      dp.leftCols<3>() = -skew(m.pw);
      dp.rightCols<3>() = Eigen::Matrix3d::Identity();
      Eigen::Matrix<double, 1, 6> j = m.grad.x() * dp.row(0) + m.grad.y() * dp.row(1);
      accumulate(j, m.d, wM * huberWeight(m.d, o.huber));
      sumM += m.d * m.d;
      ++nM;
    }
    for (const PRes& p : pRes) {
      Eigen::Matrix<double, 1, 6> j;
      j.leftCols<3>() = p.pw.cross(p.nq).transpose();  // n^T * (-[p]x) = (p x n)^T
      j.rightCols<3>() = p.nq.transpose();
      accumulate(j, p.r, wP * huberWeight(p.r, o.huber));
      sumP += p.r * p.r;
      ++nP;
    }
    // The odometry prior (robot mode): planar translation and yaw of the camera against the
    // levelled guess.
    if (robot && prior && o.priorWeight > 0) {
      const double lever = o.priorSigmaXY / glm::radians(o.priorSigmaYawDegrees);
      const Eigen::Vector3d dt = t - guess.translation();
      Eigen::Matrix<double, 1, 6> jx = Eigen::Matrix<double, 1, 6>::Zero(), jy = jx, jw = jx;
      // d t / d omega_z = z x t for the left increment about the world origin.
      jx(2) = -t.y();
      jx(3) = 1.0;
      jy(2) = t.x();
      jy(4) = 1.0;
      jw(2) = lever;
      const Eigen::Matrix3d dr = r * guess.linear().transpose();
      const double dyaw = std::atan2(dr(1, 0), dr(0, 0));
      accumulate(jx, dt.x(), o.priorWeight);
      accumulate(jy, dt.y(), o.priorWeight);
      accumulate(jw, lever * dyaw, o.priorWeight);
      if (tilt) {  // the guess's tilt (the floor's, else the unit's reading): the angle about the camera's x axis
        const Eigen::AngleAxisd aa(dr);
        const double dtilt = aa.angle() * aa.axis().dot(r.col(0));
        tiltPrior = tiltLever * dtilt;  // (in the solved coordinates: added after the reduction below)
      }
    }
    res.rmsFeature = nF ? std::sqrt(sumF / nF) : 0.0;
    res.rmsMap = nM ? std::sqrt(sumM / nM) : 0.0;
    res.rmsPoint = nP ? std::sqrt(sumP / nP) : 0.0;
    if (nP < o.minPointPairs && nF < o.minFeatureInliers) {
      tooFew = true;
      return core::fail("{}: frame {}: too few correspondences ({} point pairs, {} feature inliers)", kFn, frameIndex,
                        nP, nF);
    }
    Eigen::MatrixXd h = basis.transpose() * h6 * basis;
    Eigen::VectorXd g = basis.transpose() * g6;
    if (tiltPrior) {
      const Eigen::RowVectorXd jt = Eigen::RowVectorXd::Unit(n, 3) * tiltLever;
      h.noalias() += o.priorWeight * jt.transpose() * jt;
      g.noalias() += o.priorWeight * jt.transpose() * *tiltPrior;
    }
    // Levenberg damping keeps weakly constrained directions (a corridor, a blank wall) in place.
    const double trace = h.trace();
    for (int c = 0; c < n; ++c) h(c, c) += 1e-6 * trace / n + 1e-12;
    const Eigen::VectorXd dx = h.ldlt().solve(-g);
    if (!dx.allFinite()) {
      return core::fail("{}: frame {}: degenerate normal equations", kFn, frameIndex);
    }
    const Eigen::Matrix<double, 6, 1> delta = basis * dx;
    pose = applyIncrement(delta, pose);
    if (delta.norm() < o.convergedStep) {
      if (fine) break;
      fine = true;
    }
    if (it + 1 >= o.maxIterations / 2) fine = true;
  }
  out = pose;
  return std::nullopt;
  };
  Eigen::Isometry3d pose = guess;
  if (auto err = solveFrom(guess, result, pose)) {
    if (robot && prior && tooFew) {
      // Nothing in view overlaps the keyframes (after frames without depth, or facing a bare wall
      // up close): the robot's localised pose is trusted and the frame starts a new keyframe, so
      // the window does not go stale and every later frame fail too.
      result.worldFromCamera = toPose(guess);
      result.guessSource = "odometry (no overlap with the keyframes)";
      s.previous = s.last;
      s.last = result.worldFromCamera;
      s.makeKeyframe(frameIndex, depth, features, result.worldFromCamera);
      result.keyframe = true;
      return result;
    }
    coast();
    return *err;
  }
  // A hand-held frame with few feature inliers (motion blur, a fast turn) has an unreliable RANSAC
  // guess: solve from the constant-velocity prediction too and keep the better-aligned result.
  if (!prior && ransacPose && predicted && result.featureInliers < o.weakFeatureInliers) {
    SuperimposeResult alt = result;
    Eigen::Isometry3d altPose;
    if (!solveFrom(toEigen(*predicted), alt, altPose) && alt.pointPairs >= 0.8 * result.pointPairs &&
        alt.rmsPoint < result.rmsPoint) {
      alt.guessSource = "constant velocity (better than the features' guess)";
      alt.initialGuess = toPose(toEigen(*predicted));
      result = alt;
      pose = altPose;
    }
  }

  const core::Pose solved = toPose(pose);
  const double moved = core::Pose::translationDistance(solved, result.initialGuess);
  const double turned = core::Pose::rotationAngle(solved, result.initialGuess);
  if (moved > o.maxCorrection || turned > glm::radians(o.maxCorrectionDegrees)) {
    coast();
    return core::fail("{}: frame {}: the match moved the pose {:.3f} m / {:.1f} deg from its {} guess (limits {:.2f} m / "
                      "{:.0f} deg): failed match",
                      kFn, frameIndex, moved, glm::degrees(turned), result.guessSource, o.maxCorrection,
                      o.maxCorrectionDegrees);
  }
  result.worldFromCamera = solved;
  s.previous = s.last;
  s.last = solved;
  if (s.farFromLastKeyframe(solved)) {
    s.makeKeyframe(frameIndex, depth, features, solved);
    result.keyframe = true;
  }
  return result;
}

}  // namespace bsvr::mapping
