// Ground motion: records, synthetic motions, baseline correction and exact piecewise-linear integration.
#include "bsvr/hazards/GroundMotion.h"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace bsvr::hazards {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Parses a whole token as a double; accepts ".0050" and Fortran-free forms like "1.5E-03".
bool parseDouble(std::string_view token, double& value) {
  if (token.empty()) return false;
  if (token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

std::vector<std::string_view> splitTokens(std::string_view line, std::string_view separators = " \t\r,") {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && separators.find(line[i]) != std::string_view::npos) ++i;
    const size_t begin = i;
    while (i < line.size() && separators.find(line[i]) == std::string_view::npos) ++i;
    if (i > begin) tokens.push_back(line.substr(begin, i - begin));
  }
  return tokens;
}

double scaleOf(AccelerationUnits units) {
  switch (units) {
    case AccelerationUnits::G: return kStandardGravity;
    case AccelerationUnits::MetresPerSecond2: return 1.0;
    case AccelerationUnits::CentimetresPerSecond2: return 0.01;
  }
  return 1.0;
}

// Exact integration of a piecewise-linear acceleration sampled at dt (see the header).
void integrate(const std::vector<double>& a, double dt, std::vector<double>& v, std::vector<double>& d) {
  const size_t n = a.size();
  v.assign(n, 0.0);
  d.assign(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) {
    v[i + 1] = v[i] + dt * 0.5 * (a[i] + a[i + 1]);
    d[i + 1] = d[i] + dt * v[i] + dt * dt * (2.0 * a[i] + a[i + 1]) / 6.0;
  }
}

// Baseline correction: subtract c(t) = Σ_{k=0..3} c_k (t/T)^k from the acceleration, the smallest such polynomial
// (least squares over the samples) that makes the final velocity and displacement zero. Working on the discrete
// integrals of the basis (not the analytic polynomials) makes the end conditions exact for the integration scheme
// used by at(). A record that already ends at rest is left unchanged (c = 0); fitting the displacement instead
// would also remove genuine long-period offsets (a tapered sine's constant shift). Returns max |c(t_i)|.
double baselineCorrect(std::vector<double>& a, double dt) {
  const size_t n = a.size();
  if (n < 3) return 0.0;
  constexpr int kTerms = 4;
  const double T = dt * static_cast<double>(n - 1);
  std::vector<double> v, d;
  integrate(a, dt, v, d);
  std::array<std::vector<double>, kTerms> basis, bv, bd;
  for (int k = 0; k < kTerms; ++k) {
    basis[k].resize(n);
    for (size_t i = 0; i < n; ++i) basis[k][i] = std::pow(static_cast<double>(i) * dt / T, k);
    integrate(basis[k], dt, bv[k], bd[k]);
  }
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(kTerms + 2, kTerms + 2);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(kTerms + 2);
  for (int j = 0; j < kTerms; ++j) {
    for (int k = 0; k < kTerms; ++k) {
      double s = 0.0;
      for (size_t i = 0; i < n; ++i) s += basis[j][i] * basis[k][i];
      kkt(j, k) = s / static_cast<double>(n);
    }
    kkt(kTerms, j) = kkt(j, kTerms) = bv[j][n - 1];
    kkt(kTerms + 1, j) = kkt(j, kTerms + 1) = bd[j][n - 1];
  }
  rhs(kTerms) = v[n - 1];
  rhs(kTerms + 1) = d[n - 1];
  const Eigen::VectorXd c = kkt.fullPivLu().solve(rhs);
  double maxCorrection = 0.0;
  for (size_t i = 0; i < n; ++i) {
    double ci = 0.0;
    for (int k = 0; k < kTerms; ++k) ci += c(k) * basis[k][i];
    a[i] -= ci;
    maxCorrection = std::max(maxCorrection, std::abs(ci));
  }
  return maxCorrection;
}

core::Result<AccelerationRecord> synthetic(const char* fn, double amplitude_g, double f0, double f1,
                                           double duration, double dt, double ramp) {
  if (!std::isfinite(amplitude_g) || amplitude_g < 0.0)
    return core::fail("hazards::{}(): amplitude_g {} must be finite and >= 0", fn, amplitude_g);
  if (!std::isfinite(f0) || f0 <= 0.0 || !std::isfinite(f1) || f1 <= 0.0)
    return core::fail("hazards::{}(): frequency {} / {} Hz must be > 0", fn, f0, f1);
  if (!std::isfinite(duration) || duration <= 0.0)
    return core::fail("hazards::{}(): duration_s {} must be > 0", fn, duration);
  if (!std::isfinite(dt) || dt <= 0.0) return core::fail("hazards::{}(): dt {} must be > 0", fn, dt);
  const double fMax = std::max(f0, f1);
  if (dt >= 0.25 / fMax)
    return core::fail("hazards::{}(): dt {} s is too coarse for {} Hz (needs dt < 1/(4f) = {} s)", fn, dt, fMax,
                      0.25 / fMax);
  if (!std::isfinite(ramp)) return core::fail("hazards::{}(): ramp_s {} is not finite", fn, ramp);
  // Default ramp: a whole number of periods (at least one, at least 0.5 s). With the cosine phase below, a Hann
  // ramp of N whole periods leaves no mean velocity (∫ w'(t)·sin(ωt) dt = 0), so the steady part does not drift.
  if (ramp < 0.0) ramp = std::max(1.0, std::ceil(0.5 * f0)) / f0;
  ramp = std::min(ramp, 0.25 * duration);
  const size_t n = static_cast<size_t>(std::floor(duration / dt + 0.5)) + 1;
  const double D = dt * static_cast<double>(n - 1);
  AccelerationRecord rec;
  rec.dt = dt;
  rec.source = fmt::format("{}(amplitude {} g, {}–{} Hz, {} s, ramp {} s)", fn, amplitude_g, f0, f1, duration, ramp);
  rec.acceleration_mps2.resize(n);
  const double A = amplitude_g * kStandardGravity;
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * dt;
    double w = 1.0;
    if (ramp > 0.0) {
      if (t < ramp) w = 0.5 * (1.0 - std::cos(std::numbers::pi * t / ramp));
      else if (t > D - ramp) w = 0.5 * (1.0 - std::cos(std::numbers::pi * (D - t) / ramp));
    }
    const double phase = 2.0 * std::numbers::pi * (f0 * t + (f1 - f0) * t * t / (2.0 * D));
    rec.acceleration_mps2[i] = A * w * std::cos(phase);
  }
  return rec;
}

}  // namespace

core::Result<AccelerationUnits> parseAccelerationUnits(std::string_view text) {
  const std::string s = lower(text);
  if (s == "g") return AccelerationUnits::G;
  if (s == "mps2" || s == "m/s2" || s == "m/s^2") return AccelerationUnits::MetresPerSecond2;
  if (s == "cmps2" || s == "cm/s2" || s == "cm/s^2" || s == "gal") return AccelerationUnits::CentimetresPerSecond2;
  return core::fail("hazards::parseAccelerationUnits(): unknown units \"{}\" (expected \"g\", \"mps2\" or \"cmps2\")",
                    text);
}

double AccelerationRecord::duration() const {
  return acceleration_mps2.size() < 2 ? 0.0 : dt * static_cast<double>(acceleration_mps2.size() - 1);
}

double AccelerationRecord::peakAbs() const {
  double p = 0.0;
  for (double a : acceleration_mps2) p = std::max(p, std::abs(a));
  return p;
}

core::Result<AccelerationRecord> readAt2(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return core::fail("hazards::readAt2(): {}: cannot open", path.string());
  std::string line;
  int lineNo = 0;
  for (; lineNo < 3; ++lineNo)
    if (!std::getline(in, line))
      return core::fail("hazards::readAt2(): {}: line {}: file ends inside the 4-line header", path.string(), lineNo + 1);
  if (!std::getline(in, line))
    return core::fail("hazards::readAt2(): {}: line 4: missing the NPTS/DT header line", path.string());
  lineNo = 4;
  long npts = -1;
  double dt = std::nan("");
  const std::string up = lower(line);
  const auto nptsPos = up.find("npts");
  const auto dtPos = up.find("dt");
  if (nptsPos != std::string::npos && up.find('=', nptsPos) != std::string::npos &&
      up.find('=', nptsPos) < (dtPos == std::string::npos ? up.size() : dtPos)) {
    // "NPTS=  5000, DT= .0050 SEC"
    auto valueAfter = [&](size_t keyPos) -> std::string_view {
      const size_t eq = up.find('=', keyPos);
      if (eq == std::string::npos) return {};
      const auto tokens = splitTokens(std::string_view(line).substr(eq + 1));
      return tokens.empty() ? std::string_view{} : tokens.front();
    };
    double nptsValue = 0.0;
    if (!parseDouble(valueAfter(nptsPos), nptsValue) || nptsValue != std::floor(nptsValue))
      return core::fail("hazards::readAt2(): {}: line 4: cannot read NPTS in \"{}\"", path.string(), line);
    npts = static_cast<long>(nptsValue);
    const size_t dtKey = up.find("dt", nptsPos + 4);
    if (dtKey == std::string::npos || !parseDouble(valueAfter(dtKey), dt))
      return core::fail("hazards::readAt2(): {}: line 4: cannot read DT in \"{}\"", path.string(), line);
  } else {
    // "5000 0.005 NPTS, DT" (or just the two numbers): the first two numeric tokens.
    const auto tokens = splitTokens(line);
    std::vector<double> numbers;
    for (auto tok : tokens) {
      double x = 0.0;
      if (parseDouble(tok, x)) numbers.push_back(x);
    }
    if (numbers.size() < 2 || numbers[0] != std::floor(numbers[0]))
      return core::fail("hazards::readAt2(): {}: line 4: expected NPTS and DT (\"NPTS= 5000, DT= .0050 SEC\" or "
                        "\"5000 0.005 NPTS, DT\"), got \"{}\"", path.string(), line);
    npts = static_cast<long>(numbers[0]);
    dt = numbers[1];
  }
  if (npts <= 0) return core::fail("hazards::readAt2(): {}: line 4: NPTS {} must be > 0", path.string(), npts);
  if (!std::isfinite(dt) || dt <= 0.0)
    return core::fail("hazards::readAt2(): {}: line 4: DT {} must be > 0", path.string(), dt);

  AccelerationRecord rec;
  rec.dt = dt;
  rec.source = path.string();
  rec.acceleration_mps2.reserve(static_cast<size_t>(npts));
  while (std::getline(in, line)) {
    ++lineNo;
    for (auto tok : splitTokens(line)) {
      double x = 0.0;
      if (!parseDouble(tok, x))
        return core::fail("hazards::readAt2(): {}: line {}: \"{}\" is not a number", path.string(), lineNo, tok);
      if (!std::isfinite(x))
        return core::fail("hazards::readAt2(): {}: line {}: value \"{}\" is not finite", path.string(), lineNo, tok);
      rec.acceleration_mps2.push_back(x * kStandardGravity);
    }
  }
  if (static_cast<long>(rec.acceleration_mps2.size()) != npts)
    return core::fail("hazards::readAt2(): {}: line 4: header says NPTS={} but the file has {} values", path.string(),
                      npts, rec.acceleration_mps2.size());
  return rec;
}

core::Result<AccelerationRecord> readSeries(const std::filesystem::path& path, double dt, std::string_view units) {
  if (!std::isfinite(dt) || dt <= 0.0)
    return core::fail("hazards::readSeries(): {}: dt {} must be > 0", path.string(), dt);
  auto parsedUnits = parseAccelerationUnits(units);
  if (!parsedUnits) return core::fail("hazards::readSeries(): {}: {}", path.string(), parsedUnits.message());
  const double scale = scaleOf(*parsedUnits);
  std::ifstream in(path);
  if (!in) return core::fail("hazards::readSeries(): {}: cannot open", path.string());
  AccelerationRecord rec;
  rec.dt = dt;
  rec.source = path.string();
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::string_view view(line);
    if (const auto hash = view.find('#'); hash != std::string_view::npos) view = view.substr(0, hash);
    const auto tokens = splitTokens(view, " \t\r");
    if (tokens.empty()) continue;
    if (tokens.size() > 1)
      return core::fail("hazards::readSeries(): {}: line {}: expected one value, got {}", path.string(), lineNo,
                        tokens.size());
    double x = 0.0;
    if (!parseDouble(tokens[0], x))
      return core::fail("hazards::readSeries(): {}: line {}: \"{}\" is not a number", path.string(), lineNo, tokens[0]);
    if (!std::isfinite(x))
      return core::fail("hazards::readSeries(): {}: line {}: value \"{}\" is not finite", path.string(), lineNo,
                        tokens[0]);
    rec.acceleration_mps2.push_back(x * scale);
  }
  if (rec.acceleration_mps2.empty()) return core::fail("hazards::readSeries(): {}: no values", path.string());
  return rec;
}

core::Result<AccelerationRecord> sineMotion(double amplitude_g, double frequency_hz, double duration_s, double dt,
                                            double ramp_s) {
  return synthetic("sineMotion", amplitude_g, frequency_hz, frequency_hz, duration_s, dt, ramp_s);
}

core::Result<AccelerationRecord> sineSweep(double amplitude_g, double f0_hz, double f1_hz, double duration_s,
                                           double dt, double ramp_s) {
  return synthetic("sineSweep", amplitude_g, f0_hz, f1_hz, duration_s, dt, ramp_s);
}

core::Result<GroundMotion> GroundMotion::create(const GroundComponents& components, const GroundMotionOptions& options) {
  const std::array<const std::optional<AccelerationRecord>*, 3> comps{&components.horizontal1, &components.horizontal2,
                                                                      &components.vertical};
  const std::array<const char*, 3> names{"horizontal1", "horizontal2", "vertical"};
  double dt = 0.0;
  size_t n = 0;
  int first = -1;
  for (int c = 0; c < 3; ++c) {
    if (!comps[c]->has_value()) continue;
    const auto& rec = **comps[c];
    if (rec.acceleration_mps2.size() < 2)
      return core::fail("hazards::GroundMotion::create(): {} ({}) has fewer than 2 samples", names[c], rec.source);
    if (!std::isfinite(rec.dt) || rec.dt <= 0.0)
      return core::fail("hazards::GroundMotion::create(): {} ({}): dt {} must be > 0", names[c], rec.source, rec.dt);
    for (size_t i = 0; i < rec.acceleration_mps2.size(); ++i)
      if (!std::isfinite(rec.acceleration_mps2[i]))
        return core::fail("hazards::GroundMotion::create(): {} ({}): sample {} is not finite", names[c], rec.source, i);
    if (first < 0) {
      first = c;
      dt = rec.dt;
    } else if (std::abs(rec.dt - dt) > 1e-9 * dt) {
      return core::fail("hazards::GroundMotion::create(): {} has dt {} but {} has dt {} (resample them first)",
                        names[c], rec.dt, names[first], dt);
    }
    n = std::max(n, rec.acceleration_mps2.size());
  }
  if (first < 0) return core::fail("hazards::GroundMotion::create(): no component given");
  if (!std::isfinite(options.start_s))
    return core::fail("hazards::GroundMotion::create(): start_s {} is not finite", options.start_s);
  if (!std::isfinite(options.direction_deg))
    return core::fail("hazards::GroundMotion::create(): direction_deg {} is not finite", options.direction_deg);
  if (options.scale_to_pga_g && (!std::isfinite(*options.scale_to_pga_g) || *options.scale_to_pga_g <= 0.0))
    return core::fail("hazards::GroundMotion::create(): scale_to_pga_g {} must be > 0", *options.scale_to_pga_g);

  // Per component: pad to the common length (the ground is at rest after a shorter record), correct.
  std::array<std::vector<double>, 3> acc;
  std::array<double, 3> correction{0.0, 0.0, 0.0};
  for (int c = 0; c < 3; ++c) {
    acc[c].assign(n, 0.0);
    if (!comps[c]->has_value()) continue;
    const auto& src = (**comps[c]).acceleration_mps2;
    std::copy(src.begin(), src.end(), acc[c].begin());
    if (options.baseline_correction) correction[c] = baselineCorrect(acc[c], dt);
  }
  const double theta = options.direction_deg * std::numbers::pi / 180.0;
  const glm::dvec3 e1(std::cos(theta), std::sin(theta), 0.0);
  const glm::dvec3 e2(-std::sin(theta), std::cos(theta), 0.0);
  const glm::dvec3 e3(0.0, 0.0, 1.0);
  std::vector<glm::dvec3> a(n);
  double peak = 0.0;
  for (size_t i = 0; i < n; ++i) {
    a[i] = acc[0][i] * e1 + acc[1][i] * e2 + acc[2][i] * e3;
    peak = std::max(peak, std::hypot(a[i].x, a[i].y));
  }
  double scale = 1.0;
  if (options.scale_to_pga_g) {
    if (peak <= 0.0)
      return core::fail("hazards::GroundMotion::create(): scale_to_pga_g given but the motion has no horizontal "
                        "acceleration to scale");
    scale = *options.scale_to_pga_g * kStandardGravity / peak;
  }
  GroundMotion gm;
  gm.m_dt = dt;
  gm.m_start = options.start_s;
  gm.m_scale = scale;
  gm.m_maxCorrection = scale * std::max({correction[0], correction[1], correction[2]});
  gm.m_samples.resize(n);
  gm.m_samples[0].acceleration = scale * a[0];
  for (size_t i = 0; i + 1 < n; ++i) {
    const GroundState& s = gm.m_samples[i];
    GroundState& next = gm.m_samples[i + 1];
    next.acceleration = scale * a[i + 1];
    next.velocity = s.velocity + dt * 0.5 * (s.acceleration + next.acceleration);
    next.displacement = s.displacement + dt * s.velocity + dt * dt * (2.0 * s.acceleration + next.acceleration) / 6.0;
  }
  return gm;
}

GroundState GroundMotion::at(double t) const {
  if (m_samples.empty() || !(t >= m_start) || t > endTime()) return {};
  double u = (t - m_start) / m_dt;
  // A sample time computed as start + i*dt may land a rounding error below i: snap it so at() returns the sample.
  if (std::abs(u - std::round(u)) < 1e-9) u = std::round(u);
  size_t i = static_cast<size_t>(std::floor(u));
  if (i >= m_samples.size() - 1) {
    if (i >= m_samples.size()) i = m_samples.size() - 1;
    if (i == m_samples.size() - 1) return m_samples.back();
  }
  const double tau = t - (m_start + static_cast<double>(i) * m_dt);
  if (tau == 0.0) return m_samples[i];
  const GroundState& s = m_samples[i];
  const glm::dvec3 jerk = (m_samples[i + 1].acceleration - s.acceleration) / m_dt;
  GroundState out;
  out.acceleration = s.acceleration + jerk * tau;
  out.velocity = s.velocity + s.acceleration * tau + jerk * (tau * tau / 2.0);
  out.displacement = s.displacement + s.velocity * tau + s.acceleration * (tau * tau / 2.0) + jerk * (tau * tau * tau / 6.0);
  return out;
}

double GroundMotion::pga() const {
  double p = 0.0;
  for (const auto& s : m_samples) p = std::max(p, std::hypot(s.acceleration.x, s.acceleration.y));
  return p;
}

double GroundMotion::pgaVertical() const {
  double p = 0.0;
  for (const auto& s : m_samples) p = std::max(p, std::abs(s.acceleration.z));
  return p;
}

double GroundMotion::duration() const {
  return m_samples.size() < 2 ? 0.0 : m_dt * static_cast<double>(m_samples.size() - 1);
}

double GroundMotion::peakHorizontalDisplacement() const {
  double p = 0.0;
  for (const auto& s : m_samples) p = std::max(p, std::hypot(s.displacement.x, s.displacement.y));
  return p;
}

}  // namespace bsvr::hazards
