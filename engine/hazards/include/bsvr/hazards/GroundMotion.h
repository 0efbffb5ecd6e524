// engine/hazards: earthquake ground motion. Owns reading acceleration records (PEER NGA AT2, plain
// one-value-per-line series), synthetic motions (tapered sine, sine sweep), and the GroundMotion that
// combines up to three components into a world-frame (+z up) ground state: acceleration integrated to
// velocity and displacement with a polynomial baseline correction, so the ground ends where it started
// instead of drifting away (which would drag a kinematically driven building off the map).
//
// Integration: the corrected acceleration is taken as piecewise linear between samples and integrated
// exactly, so velocity is piecewise quadratic and displacement piecewise cubic; at() is exact at the sample
// times and consistent (v = ∫a, d = ∫v) between them.
//
// Baseline correction (documented in GroundMotion.cpp): a cubic polynomial c(t) = Σ_{k=0..3} c_k t^k is subtracted
// from the acceleration: the smallest one (least squares) for which the final velocity and displacement are exactly
// zero — the polynomial baseline-correction practice for accelerograms (cf. Boore 2001, BSSA 91(5)). For El Centro
// the correction is well below 1 % of the PGA (the test states the bound).
#pragma once
#include <glm/vec3.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::hazards {

inline constexpr double kStandardGravity = 9.80665;  // m/s^2; records in "g" are converted with it

enum class AccelerationUnits { G, MetresPerSecond2, CentimetresPerSecond2 };
// "g", "mps2" (also "m/s2", "m/s^2"), "cmps2" (also "cm/s2", "gal").
core::Result<AccelerationUnits> parseAccelerationUnits(std::string_view text);

// One component, uniformly sampled, always stored in m/s^2. Sample i is at time i*dt.
struct AccelerationRecord {
  double dt = 0.0;
  std::vector<double> acceleration_mps2;
  std::string source;  // the file, or a description of the synthetic motion

  double duration() const;  // (n-1)*dt, 0 for fewer than 2 samples
  double peakAbs() const;   // max |a|, m/s^2
};

// PEER NGA AT2: 3 text lines, then a 4th with NPTS and DT ("NPTS=  5000, DT= .0050 SEC" or
// "5000 0.005 NPTS, DT" or "5000    0.0050"), then the values in g, any number per line.
// Errors (file and line named): unreadable file, missing/unparsable NPTS/DT line, dt <= 0, NPTS <= 0,
// a token that is not a number, NaN/Inf, value count disagreeing with NPTS.
core::Result<AccelerationRecord> readAt2(const std::filesystem::path& path);
// One value per line; blank lines and '#' comments (whole line or trailing) are ignored.
// units: "g" | "mps2" | "cmps2" (see parseAccelerationUnits). Errors: dt <= 0 or not finite, unknown units,
// a bad or non-finite value (line named), no values.
core::Result<AccelerationRecord> readSeries(const std::filesystem::path& path, double dt, std::string_view units);

// a(t) = A·w(t)·cos(2πf t), A = amplitude_g·g, with cosine (Hann) ramps w of ramp_s at both ends
// (ramp_s < 0: the smallest whole number of periods that is >= 0.5 s, at most a quarter of the duration). The
// acceleration starts and ends at zero, velocity and displacement start at zero exactly; with a ramp of whole
// periods the mean velocity over the steady part is zero (no drift: the cosine phase makes ∫w'(t)·sin(ωt)dt
// vanish), and GroundMotion's baseline correction brings the final velocity and displacement to zero. The
// steady part then has displacement amplitude A/(2πf)² about a small constant offset.
// Errors: non-finite or negative amplitude, frequency <= 0, duration <= 0, dt <= 0, dt >= 1/(4f) (aliasing).
core::Result<AccelerationRecord> sineMotion(double amplitude_g, double frequency_hz, double duration_s, double dt,
                                            double ramp_s = -1.0);
// Linear chirp from f0 to f1 (instantaneous frequency f0 + (f1-f0) t/duration), same amplitude and ramps.
core::Result<AccelerationRecord> sineSweep(double amplitude_g, double f0_hz, double f1_hz, double duration_s,
                                           double dt, double ramp_s = -1.0);

struct GroundComponents {
  std::optional<AccelerationRecord> horizontal1;  // along (cos θ, sin θ, 0), θ = direction_deg
  std::optional<AccelerationRecord> horizontal2;  // along (−sin θ, cos θ, 0)
  std::optional<AccelerationRecord> vertical;     // along +z
};

struct GroundMotionOptions {
  double direction_deg = 0.0;             // rotates horizontal 1 from +x towards +y
  std::optional<double> scale_to_pga_g;   // one factor for all components so that the peak horizontal magnitude = this
  double start_s = 0.0;                   // world time of the record's first sample
  bool baseline_correction = true;
};

struct GroundState {
  glm::dvec3 acceleration{0.0};  // m/s^2, world frame
  glm::dvec3 velocity{0.0};      // m/s
  glm::dvec3 displacement{0.0};  // m, relative to the ground's rest position
};

class GroundMotion {
 public:
  // Errors: no component, an empty component, components with different dt (named), scale_to_pga_g <= 0 or
  // not finite, scaling requested but no horizontal motion, start_s not finite.
  static core::Result<GroundMotion> create(const GroundComponents& components, const GroundMotionOptions& options = {});

  // Zero before start_s and after start_s + duration(); at sample times exactly the stored sample; between,
  // the exact integral of the piecewise-linear acceleration.
  GroundState at(double t) const;

  double pga() const;           // peak horizontal magnitude of the applied (scaled, corrected) acceleration, m/s^2
  double pgaVertical() const;   // peak |a_z|, m/s^2
  double duration() const;      // s, from the first to the last sample
  double startTime() const { return m_start; }
  double endTime() const { return m_start + duration(); }
  double dt() const { return m_dt; }
  double scaleFactor() const { return m_scale; }
  // max over samples of |corrected − raw| acceleration (after scaling), m/s^2: how much the correction changed it
  double maxBaselineCorrection() const { return m_maxCorrection; }
  // Peak |displacement| over the record (horizontal magnitude), m.
  double peakHorizontalDisplacement() const;
  const std::vector<GroundState>& samples() const { return m_samples; }

 private:
  std::vector<GroundState> m_samples;  // at start + i*dt
  double m_dt = 0.0;
  double m_start = 0.0;
  double m_scale = 1.0;
  double m_maxCorrection = 0.0;
};

}  // namespace bsvr::hazards
