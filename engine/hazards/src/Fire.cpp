// Fires: closed-form t-squared heat release with decay, point-source radiation, ignition and spread.
#include "bsvr/hazards/Fire.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>

namespace bsvr::hazards {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDecayShare = 0.7;  // EN 1991-1-2 Annex E: decay begins when 70 % of the fire load is consumed

bool finite3(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}
}  // namespace

double growthAlpha(FireGrowth growth) {
  switch (growth) {
    case FireGrowth::Slow: return 0.00293;
    case FireGrowth::Medium: return 0.01172;
    case FireGrowth::Fast: return 0.0469;
    case FireGrowth::UltraFast: return 0.1876;
    case FireGrowth::Custom: break;
  }
  BSVR_ASSERT(false, "growthAlpha(): Custom growth has no standard alpha");
}

core::Result<FireGrowth> parseFireGrowth(std::string_view text) {
  const std::string s = lower(text);
  if (s == "slow") return FireGrowth::Slow;
  if (s == "medium") return FireGrowth::Medium;
  if (s == "fast") return FireGrowth::Fast;
  if (s == "ultrafast" || s == "ultra-fast" || s == "ultra_fast") return FireGrowth::UltraFast;
  return core::fail("hazards::parseFireGrowth(): unknown growth \"{}\" (expected slow, medium, fast or ultrafast)", text);
}

core::Result<FireDecay> parseFireDecay(std::string_view text) {
  const std::string s = lower(text);
  if (s == "none") return FireDecay::None;
  if (s == "linear") return FireDecay::Linear;
  if (s == "exponential") return FireDecay::Exponential;
  return core::fail("hazards::parseFireDecay(): unknown decay \"{}\" (expected none, linear or exponential)", text);
}

core::Result<Fire> Fire::create(const FireDesc& d) {
  const std::string& id = d.id;
  if (!finite3(d.position)) return core::fail("hazards::Fire::create(): fire \"{}\": position is not finite", id);
  if (!std::isfinite(d.q_max_kw) || d.q_max_kw <= 0.0)
    return core::fail("hazards::Fire::create(): fire \"{}\": q_max_kw {} must be > 0", id, d.q_max_kw);
  if (!std::isfinite(d.start_s)) return core::fail("hazards::Fire::create(): fire \"{}\": start_s is not finite", id);
  const double alpha = d.growth == FireGrowth::Custom ? d.alpha_kw_s2 : growthAlpha(d.growth);
  if (!std::isfinite(alpha) || alpha <= 0.0)
    return core::fail("hazards::Fire::create(): fire \"{}\": alpha_kw_s2 {} must be > 0", id, alpha);
  if (!(d.radiative_fraction >= 0.0 && d.radiative_fraction < 1.0))
    return core::fail("hazards::Fire::create(): fire \"{}\": radiative_fraction {} must be in [0, 1)", id,
                      d.radiative_fraction);
  if (!(d.soot_yield >= 0.0 && d.soot_yield < 1.0))
    return core::fail("hazards::Fire::create(): fire \"{}\": soot_yield {} must be in [0, 1)", id, d.soot_yield);
  if (!std::isfinite(d.heat_of_combustion_mj_kg) || d.heat_of_combustion_mj_kg <= 0.0)
    return core::fail("hazards::Fire::create(): fire \"{}\": heat_of_combustion_mj_kg {} must be > 0", id,
                      d.heat_of_combustion_mj_kg);
  if (!std::isfinite(d.fuel_energy_mj) || d.fuel_energy_mj < 0.0)
    return core::fail("hazards::Fire::create(): fire \"{}\": fuel_energy_mj {} must be >= 0", id, d.fuel_energy_mj);

  Fire f;
  f.m_desc = d;
  f.m_alpha = alpha;
  f.m_tMax = std::sqrt(d.q_max_kw / alpha);
  f.m_decayStart = kInf;
  // Time after start at which `energy` kJ has been released by the growth + steady phases, and Q then.
  auto timeForEnergy = [&](double energy, double& q) {
    const double eGrowth = alpha * f.m_tMax * f.m_tMax * f.m_tMax / 3.0;
    if (energy <= eGrowth) {
      const double t = std::cbrt(3.0 * energy / alpha);
      q = alpha * t * t;
      return t;
    }
    q = d.q_max_kw;
    return f.m_tMax + (energy - eGrowth) / d.q_max_kw;
  };
  const double fuelKj = d.fuel_energy_mj * 1000.0;
  if (fuelKj > 0.0) {
    if (d.decay == FireDecay::None) {
      f.m_decayStart = d.start_s + timeForEnergy(fuelKj, f.m_qDecay);
      f.m_decayTime = 0.0;
    } else {
      f.m_decayStart = d.start_s + timeForEnergy(kDecayShare * fuelKj, f.m_qDecay);
      const double rest = (1.0 - kDecayShare) * fuelKj;
      f.m_decayTime = d.decay == FireDecay::Linear ? 2.0 * rest / f.m_qDecay : rest / f.m_qDecay;
    }
  } else if (d.decay != FireDecay::None) {
    if (!std::isfinite(d.decay_start_s) || d.decay_start_s < 0.0)
      return core::fail("hazards::Fire::create(): fire \"{}\": decay_start_s {} must be >= 0 (or give fuel_energy_mj)",
                        id, d.decay_start_s);
    if (!std::isfinite(d.decay_time_s) || d.decay_time_s <= 0.0)
      return core::fail("hazards::Fire::create(): fire \"{}\": decay_time_s {} must be > 0 (or give fuel_energy_mj)", id,
                        d.decay_time_s);
    f.m_decayStart = d.start_s + d.decay_start_s;
    f.m_qDecay = std::min(alpha * d.decay_start_s * d.decay_start_s, d.q_max_kw);
    f.m_decayTime = d.decay_time_s;
  }
  return f;
}

double Fire::hrr(double t) const {
  const double tau = t - m_desc.start_s;
  if (!(tau >= 0.0)) return 0.0;
  if (t < m_decayStart) return std::min(m_alpha * tau * tau, m_desc.q_max_kw);
  const double s = t - m_decayStart;
  if (m_decayTime <= 0.0) return 0.0;  // burnt out
  if (m_desc.decay == FireDecay::Exponential) return m_qDecay * std::exp(-s / m_decayTime);
  return m_qDecay * std::max(0.0, 1.0 - s / m_decayTime);
}

double Fire::energyReleased(double t) const {
  auto growthEnergy = [&](double tau) {
    if (tau <= 0.0) return 0.0;
    if (tau <= m_tMax) return m_alpha * tau * tau * tau / 3.0;
    return m_alpha * m_tMax * m_tMax * m_tMax / 3.0 + m_desc.q_max_kw * (tau - m_tMax);
  };
  if (t < m_decayStart) return growthEnergy(t - m_desc.start_s);
  double e = growthEnergy(m_decayStart - m_desc.start_s);
  if (m_decayTime <= 0.0) return e;
  const double s = t - m_decayStart;
  if (m_desc.decay == FireDecay::Exponential) return e + m_qDecay * m_decayTime * (1.0 - std::exp(-s / m_decayTime));
  const double sc = std::min(s, m_decayTime);
  return e + m_qDecay * (sc - sc * sc / (2.0 * m_decayTime));
}

double Fire::massLossRate(double t) const { return hrr(t) / (m_desc.heat_of_combustion_mj_kg * 1000.0); }
double Fire::massBurnt(double t) const { return energyReleased(t) / (m_desc.heat_of_combustion_mj_kg * 1000.0); }
double Fire::sootProductionRate(double t) const { return m_desc.soot_yield * massLossRate(t); }

double Fire::endTime() const {
  if (!std::isfinite(m_decayStart)) return kInf;
  if (m_decayTime <= 0.0) return m_decayStart;
  return m_desc.decay == FireDecay::Linear ? m_decayStart + m_decayTime : kInf;
}

core::Status FireModel::validateFire(const FireDesc& fire) const {
  if (!finite3(fire.position))
    return core::fail("hazards::FireModel: fire \"{}\": position ({}, {}, {}) is not finite", fire.id, fire.position.x,
                      fire.position.y, fire.position.z);
  if (m_bounds) {
    const auto& b = *m_bounds;
    const auto& p = fire.position;
    if (p.x < b.min.x || p.y < b.min.y || p.z < b.min.z || p.x > b.max.x || p.y > b.max.y || p.z > b.max.z)
      return core::fail("hazards::FireModel: fire \"{}\": position ({}, {}, {}) is outside the map bounds "
                        "({}, {}, {})–({}, {}, {})", fire.id, p.x, p.y, p.z, b.min.x, b.min.y, b.min.z, b.max.x,
                        b.max.y, b.max.z);
  }
  for (const auto& f : m_fires)
    if (!fire.id.empty() && f.desc().id == fire.id)
      return core::fail("hazards::FireModel: fire id \"{}\" is used twice", fire.id);
  return {};
}

core::Result<FireModel> FireModel::create(const std::vector<FireDesc>& fires, const std::vector<FuelItem>& items,
                                          const std::optional<Bounds3>& bounds) {
  FireModel m;
  m.m_bounds = bounds;
  for (const auto& f : fires)
    if (auto s = m.addFire(f); !s) return s.error();
  std::set<std::string> ids;
  for (const auto& f : fires) ids.insert(f.id);
  for (size_t i = 0; i < items.size(); ++i) {
    const FuelItem& it = items[i];
    const std::string name = it.id.empty() ? fmt::format("#{}", i) : it.id;
    FireDesc probe;
    probe.id = "item " + name;
    probe.position = it.position;
    if (auto s = m.validateFire(probe); !s) return s.error();
    if (!it.id.empty() && !ids.insert(it.id).second)
      return core::fail("hazards::FireModel::create(): item id \"{}\" is used twice", it.id);
    if (!std::isfinite(it.critical_flux_kw_m2) || it.critical_flux_kw_m2 <= 0.0)
      return core::fail("hazards::FireModel::create(): item \"{}\": critical_flux_kw_m2 {} must be > 0", name,
                        it.critical_flux_kw_m2);
    if (!std::isfinite(it.ignition_hold_s) || it.ignition_hold_s < 0.0)
      return core::fail("hazards::FireModel::create(): item \"{}\": ignition_hold_s {} must be >= 0", name,
                        it.ignition_hold_s);
    if (!std::isfinite(it.mass_kg) || it.mass_kg <= 0.0)
      return core::fail("hazards::FireModel::create(): item \"{}\": mass_kg {} must be > 0", name, it.mass_kg);
    // The item's own fire must be valid too (q_max, alpha, fractions): check it now, not at ignition.
    FireDesc fd;
    fd.id = name;
    fd.position = it.position;
    fd.growth = it.growth;
    fd.alpha_kw_s2 = it.alpha_kw_s2;
    fd.q_max_kw = it.q_max_kw;
    fd.radiative_fraction = it.radiative_fraction;
    fd.soot_yield = it.soot_yield;
    fd.heat_of_combustion_mj_kg = it.heat_of_combustion_mj_kg;
    fd.decay = FireDecay::Linear;
    fd.fuel_energy_mj = it.mass_kg * it.heat_of_combustion_mj_kg;
    if (auto f = Fire::create(fd); !f) return core::fail("hazards::FireModel::create(): item {}", f.message());
  }
  m.m_items = items;
  m.m_itemFire.assign(items.size(), -1);
  m.m_exposureStart.assign(items.size(), std::nan(""));
  return m;
}

core::Status FireModel::addFire(const FireDesc& fire) {
  if (auto s = validateFire(fire); !s) return s;
  auto f = Fire::create(fire);
  if (!f) return f.error();
  m_fires.push_back(std::move(*f));
  return {};
}

void FireModel::step(double dt) {
  BSVR_ASSERT(dt > 0.0, "FireModel::step(): dt must be > 0");
  m_time += dt;
  // Decide all ignitions from the fires burning before this step's ignitions, so the order of items is irrelevant.
  std::vector<std::pair<int, double>> igniting;
  for (size_t i = 0; i < m_items.size(); ++i) {
    if (m_itemFire[i] >= 0) continue;
    const double q = radiantFlux(m_items[i].position, m_time);
    if (q >= m_items[i].critical_flux_kw_m2) {
      if (std::isnan(m_exposureStart[i])) m_exposureStart[i] = m_time;
      if (m_time - m_exposureStart[i] >= m_items[i].ignition_hold_s - 1e-9 * dt)
        igniting.emplace_back(static_cast<int>(i), q);
    } else {
      m_exposureStart[i] = std::nan("");
    }
  }
  for (const auto& [i, q] : igniting) {
    const FuelItem& it = m_items[static_cast<size_t>(i)];
    FireDesc fd;
    fd.id = it.id;
    fd.position = it.position;
    fd.growth = it.growth;
    fd.alpha_kw_s2 = it.alpha_kw_s2;
    fd.q_max_kw = it.q_max_kw;
    fd.start_s = m_time;
    fd.decay = FireDecay::Linear;
    fd.fuel_energy_mj = it.mass_kg * it.heat_of_combustion_mj_kg;
    fd.radiative_fraction = it.radiative_fraction;
    fd.soot_yield = it.soot_yield;
    fd.heat_of_combustion_mj_kg = it.heat_of_combustion_mj_kg;
    auto f = Fire::create(fd);
    BSVR_ASSERT(f.ok(), "FireModel::step(): item fire was validated at create()");
    m_itemFire[static_cast<size_t>(i)] = static_cast<int>(m_fires.size());
    m_fires.push_back(std::move(*f));
    m_events.push_back({m_time, i, it.id, q});
  }
}

double FireModel::radiantFlux(const glm::dvec3& point, double t) const {
  double q = 0.0;
  for (const auto& f : m_fires) {
    const double hrr = f.hrr(t);
    if (hrr <= 0.0) continue;
    const glm::dvec3 d = point - f.desc().position;
    const double r = std::max(std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z), kMinRadiationDistance);
    q += f.desc().radiative_fraction * hrr / (4.0 * std::numbers::pi * r * r);
  }
  return q;
}

double FireModel::totalHrr(double t) const {
  double q = 0.0;
  for (const auto& f : m_fires) q += f.hrr(t);
  return q;
}

bool FireModel::ignited(int item) const { return fireOfItem(item) >= 0; }

int FireModel::fireOfItem(int item) const {
  BSVR_ASSERT(item >= 0 && static_cast<size_t>(item) < m_items.size(), "FireModel: item index out of range");
  return m_itemFire[static_cast<size_t>(item)];
}

double FireModel::ignitionTime(int item) const {
  const int f = fireOfItem(item);
  return f < 0 ? kInf : m_fires[static_cast<size_t>(f)].desc().start_s;
}

double FireModel::burntFraction(int item, double t) const {
  const int f = fireOfItem(item);
  if (f < 0) return 0.0;
  return std::clamp(m_fires[static_cast<size_t>(f)].massBurnt(t) / m_items[static_cast<size_t>(item)].mass_kg, 0.0, 1.0);
}

double FireModel::remainingMass(int item, double t) const {
  return m_items[static_cast<size_t>(item)].mass_kg * (1.0 - burntFraction(item, t));
}

}  // namespace bsvr::hazards
