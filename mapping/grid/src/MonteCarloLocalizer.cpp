#include "bsvr/mapping/grid/MonteCarloLocalizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_set>

namespace bsvr::mapping {

namespace {

// Smallest signed difference a - b of two angles.
double angleDiff(double a, double b) { return wrapAngle(a - b); }

}  // namespace

MonteCarloLocalizer::MonteCarloLocalizer(std::shared_ptr<const LikelihoodField> field,
                                         const MonteCarloLocalizerOptions& options)
    : m_field(std::move(field)), m_options(options), m_rng(options.seed) {
  BSVR_ASSERT(m_field != nullptr, "MonteCarloLocalizer(): no likelihood field");
  BSVR_ASSERT(options.particles > 0 && options.globalParticles > 0, "MonteCarloLocalizer(): zero particles");
}

void MonteCarloLocalizer::initialize(const core::Pose& mean, const PlanarCovariance& covariance) {
  const PlanarPose m = PlanarPose::fromPose(mean);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double sx = std::sqrt(std::max(0.0, covariance[0])), sy = std::sqrt(std::max(0.0, covariance[4]));
  const double sa = std::sqrt(std::max(0.0, covariance[8]));
  m_particles.assign(m_options.particles, {});
  const double w = 1.0 / static_cast<double>(m_particles.size());
  for (Particle& p : m_particles) {
    p.pose = {m.x + sx * n01(m_rng), m.y + sy * n01(m_rng), wrapAngle(m.yaw + sa * n01(m_rng))};
    p.weight = w;
  }
}

core::Status MonteCarloLocalizer::initializeGlobal() {
  const core::OccupancyGrid& g = m_field->grid();
  std::vector<std::pair<int, int>> free;
  for (int y = 0; y < g.height(); ++y)
    for (int x = 0; x < g.width(); ++x)
      if (g.state(x, y) == core::CellState::Free) free.emplace_back(x, y);
  if (free.empty())
    return core::fail("mapping::MonteCarloLocalizer::initializeGlobal(): the {} x {} map has no free cell", g.width(),
                      g.height());
  std::uniform_int_distribution<std::size_t> pick(0, free.size() - 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  m_particles.assign(m_options.globalParticles, {});
  const double w = 1.0 / static_cast<double>(m_particles.size());
  const double r = g.resolution();
  for (Particle& p : m_particles) {
    const auto [cx, cy] = free[pick(m_rng)];
    const glm::dvec3 world = g.origin().apply(glm::dvec3((cx + u01(m_rng)) * r, (cy + u01(m_rng)) * r, 0.0));
    p.pose = {world.x, world.y, wrapAngle((u01(m_rng) * 2.0 - 1.0) * std::numbers::pi)};
    p.weight = w;
  }
  return {};
}

void MonteCarloLocalizer::predict(const core::Pose& odomPrevious, const core::Pose& odomNow) {
  if (m_particles.empty()) return;
  const PlanarPose a = PlanarPose::fromPose(odomPrevious), b = PlanarPose::fromPose(odomNow);
  if (!std::isfinite(a.x + a.y + a.yaw + b.x + b.y + b.yaw)) return;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double trans = std::hypot(dx, dy);
  // Probabilistic Robotics table 5.6; a near-zero translation has no defined direction.
  double rot1 = trans < 0.01 ? 0.0 : angleDiff(std::atan2(dy, dx), a.yaw);
  const double rot = angleDiff(b.yaw, a.yaw);
  double rot2 = angleDiff(rot, rot1);
  // Driving backwards: the noise follows the smaller of the direction and its reverse (as AMCL).
  const double rot1n = std::min(std::abs(rot1), std::abs(angleDiff(rot1, std::numbers::pi)));
  const double rot2n = std::min(std::abs(rot2), std::abs(angleDiff(rot2, std::numbers::pi)));
  const double al1 = m_options.alpha1, al2 = m_options.alpha2, al3 = m_options.alpha3, al4 = m_options.alpha4;
  const double sRot1 = std::sqrt(al1 * rot1n * rot1n + al2 * trans * trans);
  const double sTrans = std::sqrt(al3 * trans * trans + al4 * (rot1n * rot1n + rot2n * rot2n));
  const double sRot2 = std::sqrt(al1 * rot2n * rot2n + al2 * trans * trans);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (Particle& p : m_particles) {
    const double r1 = rot1 - sRot1 * n01(m_rng);
    const double t = trans - sTrans * n01(m_rng);
    const double r2 = rot2 - sRot2 * n01(m_rng);
    p.pose.x += t * std::cos(p.pose.yaw + r1) + m_options.jitterXY * n01(m_rng);
    p.pose.y += t * std::sin(p.pose.yaw + r1) + m_options.jitterXY * n01(m_rng);
    p.pose.yaw = wrapAngle(p.pose.yaw + r1 + r2 + m_options.jitterYaw * n01(m_rng));
  }
}

bool MonteCarloLocalizer::correct(const std::vector<core::LaserScan>& scans) {
  if (m_particles.empty()) return false;
  std::vector<glm::dvec2> pts;
  for (const core::LaserScan& s : scans) {
    const auto e = LikelihoodField::baseEndpoints(s, m_options.beamStride);
    pts.insert(pts.end(), e.begin(), e.end());
  }
  if (pts.empty()) return false;
  std::vector<double> logw(m_particles.size());
  double maxLog = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m_particles.size(); ++i) {
    const double prior = m_particles[i].weight > 0.0 ? std::log(m_particles[i].weight) : -1e300;
    logw[i] = prior + m_options.likelihoodScale * m_field->logLikelihood(pts, m_particles[i].pose);
    maxLog = std::max(maxLog, logw[i]);
  }
  double sum = 0.0;
  for (std::size_t i = 0; i < m_particles.size(); ++i) {
    m_particles[i].weight = std::exp(logw[i] - maxLog);
    sum += m_particles[i].weight;
  }
  double sumSq = 0.0;
  for (Particle& p : m_particles) {
    p.weight /= sum;
    sumSq += p.weight * p.weight;
  }
  const double ess = 1.0 / sumSq;
  if (ess < m_options.resampleThreshold * static_cast<double>(m_particles.size()) ||
      (m_options.kldSampling && m_particles.size() > m_options.maxParticles))
    resample();
  return true;
}

void MonteCarloLocalizer::shift(const core::Pose& delta) {
  const PlanarPose d = PlanarPose::fromPose(delta);
  const double c = std::cos(d.yaw), s = std::sin(d.yaw);
  for (Particle& p : m_particles) {
    const double x = p.pose.x, y = p.pose.y;
    p.pose = {d.x + c * x - s * y, d.y + s * x + c * y, wrapAngle(p.pose.yaw + d.yaw)};
  }
}

std::size_t MonteCarloLocalizer::kldBound(std::size_t bins) const {
  if (bins <= 1) return m_options.minParticles;
  const double k = static_cast<double>(bins - 1);
  const double a = 2.0 / (9.0 * k);
  const double b = 1.0 - a + std::sqrt(a) * m_options.kldZ;
  const double n = k / (2.0 * m_options.kldError) * b * b * b;
  return std::clamp(static_cast<std::size_t>(std::ceil(n)), m_options.minParticles, m_options.maxParticles);
}

void MonteCarloLocalizer::resample() {
  ++m_resamples;
  const std::size_t n = m_particles.size();
  std::vector<double> cumulative(n);
  double acc = 0.0;
  for (std::size_t i = 0; i < n; ++i) cumulative[i] = (acc += m_particles[i].weight);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Particle> out;
  if (!m_options.kldSampling) {
    // Low-variance (systematic) resampling: one random offset, evenly spaced pointers. A cloud larger
    // than `particles` (after initializeGlobal()) halves each time, so a still-spread belief keeps
    // its extra particles for a few updates.
    const std::size_t target = n > m_options.particles ? std::max(m_options.particles, n / 2) : n;
    out.reserve(target);
    const double step = acc / static_cast<double>(target);
    double u = u01(m_rng) * step;
    std::size_t i = 0;
    for (std::size_t m = 0; m < target; ++m, u += step) {
      while (i + 1 < n && cumulative[i] < u) ++i;
      out.push_back({m_particles[i].pose, 1.0 / static_cast<double>(target)});
    }
  } else {
    // KLD-sampling: draw until the count bounds the KL divergence for the bins occupied so far.
    std::unordered_set<std::uint64_t> bins;
    auto binOf = [&](const PlanarPose& p) {
      const auto bx = static_cast<std::int64_t>(std::floor(p.x / m_options.kldBinXY));
      const auto by = static_cast<std::int64_t>(std::floor(p.y / m_options.kldBinXY));
      const auto ba = static_cast<std::int64_t>(std::floor(p.yaw / m_options.kldBinYaw));
      return (static_cast<std::uint64_t>(bx & 0x1fffff) << 42) | (static_cast<std::uint64_t>(by & 0x1fffff) << 21) |
             static_cast<std::uint64_t>(ba & 0x1fffff);
    };
    while (out.size() < m_options.maxParticles &&
           (out.size() < m_options.minParticles || out.size() < kldBound(bins.size()))) {
      const double u = u01(m_rng) * acc;
      const std::size_t i = std::min<std::size_t>(
          static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin()),
          n - 1);
      out.push_back({m_particles[i].pose, 0.0});
      bins.insert(binOf(out.back().pose));
    }
    for (Particle& p : out) p.weight = 1.0 / static_cast<double>(out.size());
  }
  m_particles = std::move(out);
}

ParticleEstimate MonteCarloLocalizer::estimate() const {
  ParticleEstimate e;
  e.particles = m_particles.size();
  if (m_particles.empty()) return e;
  double sw = 0.0, mx = 0.0, my = 0.0, cs = 0.0, sn = 0.0, sq = 0.0;
  for (const Particle& p : m_particles) {
    sw += p.weight;
    mx += p.weight * p.pose.x;
    my += p.weight * p.pose.y;
    cs += p.weight * std::cos(p.pose.yaw);
    sn += p.weight * std::sin(p.pose.yaw);
    sq += p.weight * p.weight;
  }
  if (!(sw > 0.0)) return e;
  e.mean = {mx / sw, my / sw, std::atan2(sn, cs)};
  e.effectiveSampleSize = sw * sw / sq;
  PlanarCovariance c{};
  for (const Particle& p : m_particles) {
    const double d[3] = {p.pose.x - e.mean.x, p.pose.y - e.mean.y, angleDiff(p.pose.yaw, e.mean.yaw)};
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c[r * 3 + k] += p.weight * d[r] * d[k];
  }
  for (double& v : c) v /= sw;
  e.covariance = c;
  return e;
}

}  // namespace bsvr::mapping
