// mapping/grid: AMCL-style Monte-Carlo localisation on a likelihood field (Probabilistic Robotics,
// ch. 8). Particles are planar poses; the motion update samples the odometry motion model
// (sample_motion_model_odometry, alpha1..alpha4), the measurement update weights each particle by
// the likelihood field (tempered, because neighbouring beams are not independent), and low-variance
// resampling runs when the effective sample size falls below a share of the particle count.
// KLD-sampling (Fox 2003) optionally adapts the particle count between min and max.
// Deterministic: all randomness comes from one std::mt19937_64 seeded from Options::seed.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "bsvr/core/Pose.h"
#include "bsvr/core/Result.h"
#include "bsvr/core/RobotPlatform.h"
#include "bsvr/mapping/grid/LikelihoodField.h"
#include "bsvr/mapping/grid/PlanarPose.h"

namespace bsvr::mapping {

struct MonteCarloLocalizerOptions {
  std::size_t particles = 1000;         // count after initialize() (and fixed without KLD)
  // Count after initializeGlobal(); without KLD it halves at each resampling down to `particles`.
  std::size_t globalParticles = 20000;
  // Odometry motion noise (Probabilistic Robotics table 5.6, as AMCL's "diff" model; the std-devs
  // are sqrt(a * rot^2 + b * trans^2)):
  double alpha1 = 0.05;   // rotation noise from rotation
  double alpha2 = 0.002;  // rotation noise from translation (rad^2 per m^2)
  double alpha3 = 0.01;   // translation noise from translation
  double alpha4 = 0.005;  // translation noise from rotation (m^2 per rad^2)
  // Noise added on every motion update, even at rest, so the cloud does not collapse onto one pose.
  double jitterXY = 0.003;   // metres
  double jitterYaw = 0.002;  // radians
  // Measurement update.
  int beamStride = 20;             // use every n-th beam of each scan
  double likelihoodScale = 0.2;    // multiplies the summed beam log-likelihood (tempering)
  double resampleThreshold = 0.5;  // resample when ESS < threshold * particle count
  // KLD-sampling (off: the count stays fixed).
  bool kldSampling = false;
  std::size_t minParticles = 300, maxParticles = 5000;
  double kldError = 0.02, kldZ = 2.33;  // epsilon and the upper (1 - delta) quantile (0.99)
  double kldBinXY = 0.1, kldBinYaw = 0.1745;  // metres, radians
  std::uint64_t seed = 1;
};

struct Particle {
  PlanarPose pose;
  double weight = 0.0;
};

// A weighted mean and covariance of the particle cloud.
struct ParticleEstimate {
  PlanarPose mean;
  PlanarCovariance covariance{};
  double effectiveSampleSize = 0.0;
  std::size_t particles = 0;
};

class MonteCarloLocalizer {
 public:
  MonteCarloLocalizer(std::shared_ptr<const LikelihoodField> field, const MonteCarloLocalizerOptions& options = {});

  // Gaussian cloud around `mean` (map frame). Only the diagonal of the covariance is used.
  void initialize(const core::Pose& mean, const PlanarCovariance& covariance);
  // Uniform over the Free cells of the map with uniform yaw. Fails when the map has no Free cell.
  core::Status initializeGlobal();
  bool initialized() const { return !m_particles.empty(); }

  // Motion update from two odometry poses (the odometry's own frame): the relative motion
  // odomPrevious^-1 * odomNow is applied to each particle with sampled noise.
  void predict(const core::Pose& odomPrevious, const core::Pose& odomNow);
  // Measurement update with every scan (each has its own mount); resamples when needed. Scans with no
  // valid beam leave the weights as they were. Returns false when nothing was usable.
  bool correct(const std::vector<core::LaserScan>& scans);
  // Moves every particle by the same rigid correction (map frame): particle := delta * particle.
  void shift(const core::Pose& delta);

  ParticleEstimate estimate() const;
  const std::vector<Particle>& particles() const { return m_particles; }
  std::size_t resampleCount() const { return m_resamples; }
  const MonteCarloLocalizerOptions& options() const { return m_options; }

 private:
  void resample();
  std::size_t kldBound(std::size_t bins) const;

  std::shared_ptr<const LikelihoodField> m_field;
  MonteCarloLocalizerOptions m_options;
  std::mt19937_64 m_rng;
  std::vector<Particle> m_particles;
  std::size_t m_resamples = 0;
};

}  // namespace bsvr::mapping
