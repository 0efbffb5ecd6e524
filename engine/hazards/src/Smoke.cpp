// Two-zone smoke model: plume entrainment, layer mass/enthalpy/soot balances, hydrostatic vent flows.
//
// Per room the state is the upper layer's mass m, absolute enthalpy H = c_p·m·T and soot mass. At ambient
// pressure the ideal gas gives V_u = m·T·R/P = H/(c_p·ρa·Ta), so the interface height follows from the enthalpy
// alone; the lower layer (ambient, clean) fills the rest, with mass ρa·A·z_i. Each substep solves the floor
// pressure of every room so that the room's total gas volume stays constant (Σ ṁ·T/Ta in − out + Q/(c_p·Ta)
// + ṁ_fuel = 0), which is what drives gas out through the openings and the leak; then the layers are advanced
// with explicit Euler.
#include "bsvr/hazards/Smoke.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace bsvr::hazards {
namespace {

constexpr double kCp = 1.012;            // kJ/(kg·K), air
constexpr double kGravity = 9.80665;     // m/s²
constexpr double kPressure = 101325.0;   // Pa
constexpr double kGasConstant = 287.05;  // J/(kg·K), air
constexpr double kDischarge = 0.7;       // orifice discharge coefficient of doors and windows
constexpr double kStefanBoltzmann = 5.670374e-11;  // kW/(m²·K⁴)
constexpr double kZukoski = 0.21;        // Zukoski, Kubota & Cetegen (1980): ṁ = 0.21·ρa·√(g z)·z²·Q*^(1/3)
constexpr double kTinyMass = 1e-9;
constexpr double kPressureTolerance = 1e-10;  // kg/s: residual of the volume balance after the pressure solve       // kg: an upper layer lighter than this is "no layer"

constexpr double kelvin(double c) { return c + 273.15; }

// Zukoski's point-source plume mass flow at height z above the source, kg/s, for convective HRR q (kW):
// ṁ = 0.21·(ρa²·g/(c_p·Ta))^(1/3)·q^(1/3)·z^(5/3) (the Q* form rearranged).
double plumeMassFlow(double q, double z, double rhoA, double tA) {
  if (q <= 0.0 || z <= 0.0) return 0.0;
  return kZukoski * std::cbrt(rhoA * rhoA * kGravity / (kCp * tA)) * std::cbrt(q) * std::pow(z, 5.0 / 3.0);
}

// ∫ sqrt(|p(z)|) dz over a segment where p is linear from p1 to p2 without a sign change.
double sqrtIntegral(double p1, double p2, double length) {
  const double a = std::abs(p1), b = std::abs(p2);
  const double sa = std::sqrt(a), sb = std::sqrt(b);
  if (sa + sb <= 0.0) return 0.0;
  return 2.0 / 3.0 * length * (a + sa * sb + b) / (sa + sb);
}

double shoelace(const std::vector<glm::dvec2>& p) {
  double s = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    s += a.x * b.y - b.x * a.y;
  }
  return std::abs(s) / 2.0;
}

struct Side {  // one side of an opening, as seen by the flow computation
  bool outside = true;
  double floorZ = 0.0;
  double interfaceZ = 0.0;  // absolute; above the opening for outside
  double rhoUpper = 0.0;
  double pressure = 0.0;    // at its floor, relative to ambient at the same elevation
  // pressure relative to outside ambient at absolute height Z
  double deltaP(double Z, double rhoA) const {
    if (outside) return 0.0;
    return pressure + kGravity * (rhoA - rhoUpper) * std::max(0.0, Z - interfaceZ);
  }
  bool upperAt(double Z) const { return !outside && Z > interfaceZ; }
};

// Mass flows through one opening between side a and side b, split by source layer.
struct VentFlow {
  double aUpperToB = 0.0, aLowerToB = 0.0, bUpperToA = 0.0, bLowerToA = 0.0;
};

VentFlow ventFlow(const Side& a, const Side& b, double zBottom, double zTop, double width, double rhoA) {
  VentFlow f;
  std::vector<double> cuts{zBottom, zTop};
  for (const Side* s : {&a, &b})
    if (!s->outside && s->interfaceZ > zBottom && s->interfaceZ < zTop) cuts.push_back(s->interfaceZ);
  std::sort(cuts.begin(), cuts.end());
  for (size_t k = 0; k + 1 < cuts.size(); ++k) {
    double z1 = cuts[k];
    const double z2 = cuts[k + 1];
    if (z2 - z1 <= 1e-12) continue;
    const double p1 = a.deltaP(z1, rhoA) - b.deltaP(z1, rhoA);
    const double p2 = a.deltaP(z2, rhoA) - b.deltaP(z2, rhoA);
    // Split at the neutral plane, where the flow changes direction.
    std::vector<std::pair<double, double>> pieces;  // (z_end, p_end) after z1
    double zs = z2;
    if ((p1 > 0.0 && p2 < 0.0) || (p1 < 0.0 && p2 > 0.0)) {
      zs = z1 + (z2 - z1) * p1 / (p1 - p2);
      pieces.emplace_back(zs, 0.0);
    }
    pieces.emplace_back(z2, p2);
    double pStart = p1;
    for (const auto& [zEnd, pEnd] : pieces) {
      const double mid = 0.5 * (z1 + zEnd);
      const double pMid = 0.5 * (pStart + pEnd);
      if (pMid != 0.0) {
        const bool aToB = pMid > 0.0;
        const Side& src = aToB ? a : b;
        const bool upper = src.upperAt(mid);
        const double rho = upper ? src.rhoUpper : rhoA;
        const double m = kDischarge * width * std::sqrt(2.0 * rho) * sqrtIntegral(pStart, pEnd, zEnd - z1);
        if (aToB) (upper ? f.aUpperToB : f.aLowerToB) += m;
        else (upper ? f.bUpperToA : f.bLowerToA) += m;
      }
      z1 = zEnd;
      pStart = pEnd;
    }
  }
  return f;
}

}  // namespace

core::Result<SmokeModel> SmokeModel::create(std::vector<RoomDesc> rooms, const SmokeOptions& options) {
  if (rooms.empty()) return core::fail("hazards::SmokeModel::create(): no rooms");
  if (!(options.heat_loss_fraction >= 0.0 && options.heat_loss_fraction <= 1.0))
    return core::fail("hazards::SmokeModel::create(): heat_loss_fraction {} must be in [0, 1]",
                      options.heat_loss_fraction);
  if (!(options.max_substep_s > 0.0))
    return core::fail("hazards::SmokeModel::create(): max_substep_s {} must be > 0", options.max_substep_s);
  if (!(options.visibility_c > 0.0))
    return core::fail("hazards::SmokeModel::create(): visibility_c {} must be > 0", options.visibility_c);
  if (!std::isfinite(options.ambient_c) || kelvin(options.ambient_c) <= 0.0)
    return core::fail("hazards::SmokeModel::create(): ambient_c {} is not a temperature", options.ambient_c);
  SmokeModel m;
  m.m_options = options;
  for (size_t i = 0; i < rooms.size(); ++i) {
    const RoomDesc& r = rooms[i];
    const std::string name = r.name.empty() ? fmt::format("#{}", i) : r.name;
    double area = r.floor_area_m2;
    if (!r.polygon.empty()) {
      if (r.polygon.size() < 3) return core::fail("hazards::SmokeModel::create(): room \"{}\": polygon has < 3 points", name);
      area = shoelace(r.polygon);
    }
    if (!std::isfinite(area) || area <= 0.0)
      return core::fail("hazards::SmokeModel::create(): room \"{}\": floor area {} m² must be > 0", name, area);
    if (!std::isfinite(r.ceiling_height_m) || r.ceiling_height_m <= 0.0)
      return core::fail("hazards::SmokeModel::create(): room \"{}\": ceiling_height_m {} must be > 0", name,
                        r.ceiling_height_m);
    if (!std::isfinite(r.floor_z)) return core::fail("hazards::SmokeModel::create(): room \"{}\": floor_z is not finite", name);
    if (!std::isfinite(r.leakage_area_m2) || r.leakage_area_m2 < 0.0)
      return core::fail("hazards::SmokeModel::create(): room \"{}\": leakage_area_m2 {} must be >= 0", name,
                        r.leakage_area_m2);
    for (size_t k = 0; k < r.openings.size(); ++k) {
      const Opening& o = r.openings[k];
      if (o.to != Opening::kOutside && (o.to < 0 || static_cast<size_t>(o.to) >= rooms.size() || o.to == static_cast<int>(i)))
        return core::fail("hazards::SmokeModel::create(): room \"{}\": opening {}: \"to\" {} is not another room or "
                          "outside (-1)", name, k, o.to);
      if (!std::isfinite(o.width_m) || o.width_m <= 0.0)
        return core::fail("hazards::SmokeModel::create(): room \"{}\": opening {}: width_m {} must be > 0", name, k,
                          o.width_m);
      if (!std::isfinite(o.sill_m) || !std::isfinite(o.soffit_m) || o.sill_m < 0.0 || o.sill_m >= o.soffit_m)
        return core::fail("hazards::SmokeModel::create(): room \"{}\": opening {}: sill_m {} must be >= 0 and below "
                          "soffit_m {}", name, k, o.sill_m, o.soffit_m);
      if (o.soffit_m > r.ceiling_height_m + 1e-9)
        return core::fail("hazards::SmokeModel::create(): room \"{}\": opening {}: soffit_m {} is above the ceiling {}",
                          name, k, o.soffit_m, r.ceiling_height_m);
    }
    m.m_area.push_back(area);
  }
  m.m_rooms = std::move(rooms);
  m.m_upper.assign(m.m_rooms.size(), Layer{});
  m.m_pressure.assign(m.m_rooms.size(), 0.0);
  m.m_states.assign(m.m_rooms.size(), RoomState{});
  m.updateStates();
  return m;
}

double SmokeModel::roomGasMass(int i) const {
  const double tA = kelvin(m_options.ambient_c);
  const double rhoA = kPressure / (kGasConstant * tA);
  return m_upper[static_cast<size_t>(i)].mass + rhoA * m_area[static_cast<size_t>(i)] * m_states[static_cast<size_t>(i)].layer_height_m;
}

double SmokeModel::upperExcessEnthalpy(int i) const {
  const Layer& l = m_upper[static_cast<size_t>(i)];
  return l.enthalpy - kCp * l.mass * kelvin(m_options.ambient_c);
}

void SmokeModel::updateStates() {
  const double tA = kelvin(m_options.ambient_c);
  const double rhoA = kPressure / (kGasConstant * tA);
  for (size_t i = 0; i < m_rooms.size(); ++i) {
    const Layer& l = m_upper[i];
    RoomState& s = m_states[i];
    const double H = m_rooms[i].ceiling_height_m;
    s.upper_mass_kg = l.mass;
    s.soot_mass_kg = l.soot;
    if (l.mass > kTinyMass) {
      s.upper_temperature_c = l.enthalpy / (kCp * l.mass) - 273.15;
      s.upper_volume_m3 = l.enthalpy / (kCp * rhoA * tA);
    } else {
      s.upper_temperature_c = m_options.ambient_c;
      s.upper_volume_m3 = 0.0;
    }
    s.layer_height_m = std::clamp(H - s.upper_volume_m3 / m_area[i], 0.0, H);
    s.soot_density_kg_m3 = s.upper_volume_m3 > 0.0 ? l.soot / s.upper_volume_m3 : 0.0;
    s.extinction_per_m = kSootMassExtinction * s.soot_density_kg_m3;
    s.visibility_m = s.extinction_per_m > 0.0
                         ? std::min(m_options.visibility_c / s.extinction_per_m, kClearVisibility)
                         : kClearVisibility;
    s.floor_pressure_pa = m_pressure[i];
    const double emissivity = 1.0 - std::exp(-s.extinction_per_m * (H - s.layer_height_m));
    const double tU = kelvin(s.upper_temperature_c);
    s.layer_flux_kw_m2 = std::max(0.0, emissivity * kStefanBoltzmann * (std::pow(tU, 4) - std::pow(tA, 4)));
    const bool belowHead = s.layer_height_m < m_options.head_height_m;
    s.untenable_temperature = belowHead && s.upper_temperature_c >= m_options.tenable_temperature_c;
    s.untenable_visibility = belowHead && s.visibility_m < m_options.tenable_visibility_m;
    s.untenable_radiation = s.layer_flux_kw_m2 >= m_options.tenable_flux_kw_m2;
  }
}

void SmokeModel::step(double dt, const std::vector<RoomFire>& fires) {
  BSVR_ASSERT(dt >= 0.0, "SmokeModel::step(): dt must be >= 0");
  const size_t n = m_rooms.size();
  for (const auto& f : fires) BSVR_ASSERT(f.room >= 0 && static_cast<size_t>(f.room) < n, "SmokeModel::step(): fire room out of range");
  const double tA = kelvin(m_options.ambient_c);
  const double rhoA = kPressure / (kGasConstant * tA);

  // Openings as undirected vents between room a and b (b = -1: outside), absolute heights.
  struct Vent {
    int a, b;
    double zBottom, zTop, width;
  };
  std::vector<Vent> vents;
  for (size_t i = 0; i < n; ++i)
    for (const auto& o : m_rooms[i].openings)
      vents.push_back({static_cast<int>(i), o.to, m_rooms[i].floor_z + o.sill_m, m_rooms[i].floor_z + o.soffit_m, o.width_m});
  std::vector<std::vector<int>> roomVents(n);
  for (size_t v = 0; v < vents.size(); ++v) {
    roomVents[static_cast<size_t>(vents[v].a)].push_back(static_cast<int>(v));
    if (vents[v].b >= 0) roomVents[static_cast<size_t>(vents[v].b)].push_back(static_cast<int>(v));
  }

  // Per-room fire terms (constant over the step).
  std::vector<double> qGas(n, 0.0), qLoss(n, 0.0), fuelMass(n, 0.0), soot(n, 0.0);
  for (const auto& f : fires) {
    const double qc = std::max(0.0, f.hrr_kw) * (1.0 - f.radiative_fraction);
    const auto r = static_cast<size_t>(f.room);
    qGas[r] += qc * (1.0 - m_options.heat_loss_fraction);
    qLoss[r] += qc * m_options.heat_loss_fraction;
    fuelMass[r] += std::max(0.0, f.mass_loss_rate_kg_s);
    soot[r] += std::max(0.0, f.soot_rate_kg_s);
  }

  const double tEnd = m_time + dt;
  double remaining = dt;
  std::vector<Side> sides(n);
  std::vector<double> tU(n), zI(n);
  while (remaining > 1e-12) {
    for (size_t i = 0; i < n; ++i) {
      const Layer& l = m_upper[i];
      const double H = m_rooms[i].ceiling_height_m;
      tU[i] = l.mass > kTinyMass ? l.enthalpy / (kCp * l.mass) : tA;
      const double vol = l.mass > kTinyMass ? l.enthalpy / (kCp * rhoA * tA) : 0.0;
      zI[i] = std::clamp(H - vol / m_area[i], 0.0, H);
      sides[i].outside = false;
      sides[i].floorZ = m_rooms[i].floor_z;
      sides[i].interfaceZ = m_rooms[i].floor_z + zI[i];
      sides[i].rhoUpper = rhoA * tA / tU[i];
    }
    const Side outside{};
    auto sideOf = [&](int r) -> const Side& { return r < 0 ? outside : sides[static_cast<size_t>(r)]; };
    auto tempOf = [&](int r, bool upper) { return (r >= 0 && upper) ? tU[static_cast<size_t>(r)] : tA; };
    auto leak = [&](size_t i, double p, double& outUpper, double& outLower, double& in) {
      outUpper = outLower = in = 0.0;
      const double area = m_rooms[i].leakage_area_m2;
      if (area <= 0.0 || p == 0.0) return;
      const bool lowerPresent = zI[i] > 1e-6;
      if (p > 0.0) {
        const double rho = lowerPresent ? rhoA : sides[i].rhoUpper;
        (lowerPresent ? outLower : outUpper) = kDischarge * area * std::sqrt(2.0 * rho * p);
      } else {
        in = kDischarge * area * std::sqrt(2.0 * rhoA * -p);
      }
    };
    // Volume residual of room i for floor pressure p (others at their current pressure), kg/s-equivalent.
    auto residual = [&](size_t i, double p) {
      sides[i].pressure = p;
      double r = qGas[i] / (kCp * tA) + fuelMass[i];
      double lu, ll, li;
      leak(i, p, lu, ll, li);
      r += li - ll - lu * tU[i] / tA;
      for (int vi : roomVents[i]) {
        const Vent& v = vents[static_cast<size_t>(vi)];
        const VentFlow f = ventFlow(sideOf(v.a), sideOf(v.b), v.zBottom, v.zTop, v.width, rhoA);
        const bool isA = v.a == static_cast<int>(i);
        const int other = isA ? v.b : v.a;
        const double outU = isA ? f.aUpperToB : f.bUpperToA, outL = isA ? f.aLowerToB : f.bLowerToA;
        const double inU = isA ? f.bUpperToA : f.aUpperToB, inL = isA ? f.bLowerToA : f.aLowerToB;
        r += inU * tempOf(other, true) / tA + inL - outU * tU[i] / tA - outL;
      }
      return r;
    };
    // Floor pressures: each room's residual falls monotonically with its own pressure, so one bisection sweep
    // (Gauss–Seidel) gets close; rooms joined by wide doors are strongly coupled, where Gauss–Seidel crawls, so a
    // damped Newton iteration on all pressures together (finite-difference Jacobian) finishes the solve.
    auto bisect = [&](size_t i) {
      const double p0 = m_pressure[i];
      double lo = p0 - 1.0, hi = p0 + 1.0;
      for (int k = 0; k < 60 && residual(i, lo) < 0.0; ++k) lo -= 2.0 * (hi - lo);
      for (int k = 0; k < 60 && residual(i, hi) > 0.0; ++k) hi += 2.0 * (hi - lo);
      for (int k = 0; k < 200 && hi - lo > 1e-12 * std::max(1.0, std::abs(lo)); ++k) {
        const double mid = 0.5 * (lo + hi);
        if (residual(i, mid) > 0.0) lo = mid;
        else hi = mid;
      }
      m_pressure[i] = 0.5 * (lo + hi);
      sides[i].pressure = m_pressure[i];
    };
    for (size_t i = 0; i < n; ++i) bisect(i);
    if (n > 1) {
      auto residualAll = [&](const Eigen::VectorXd& p, Eigen::VectorXd& r) {
        for (size_t i = 0; i < n; ++i) sides[i].pressure = p(static_cast<Eigen::Index>(i));
        for (size_t i = 0; i < n; ++i) r(static_cast<Eigen::Index>(i)) = residual(i, p(static_cast<Eigen::Index>(i)));
      };
      const auto N = static_cast<Eigen::Index>(n);
      Eigen::VectorXd p(N), r(N), rTrial(N), pTrial(N);
      for (size_t i = 0; i < n; ++i) p(static_cast<Eigen::Index>(i)) = m_pressure[i];
      residualAll(p, r);
      Eigen::MatrixXd jac(N, N);
      for (int iter = 0; iter < 40 && r.cwiseAbs().maxCoeff() > kPressureTolerance; ++iter) {
        for (Eigen::Index j = 0; j < N; ++j) {
          pTrial = p;
          const double delta = 1e-7 * std::max(1.0, std::abs(p(j)));
          pTrial(j) += delta;
          residualAll(pTrial, rTrial);
          jac.col(j) = (rTrial - r) / delta;
        }
        const Eigen::VectorXd dp = jac.fullPivLu().solve(-r);
        bool accepted = false;
        for (double step = 1.0; step > 1e-6 && dp.allFinite(); step *= 0.5) {
          pTrial = p + step * dp;
          residualAll(pTrial, rTrial);
          if (rTrial.norm() < r.norm()) {
            p = pTrial;
            r = rTrial;
            accepted = true;
            break;
          }
        }
        if (!accepted) {  // fall back on a Gauss–Seidel sweep
          for (size_t i = 0; i < n; ++i) m_pressure[i] = p(static_cast<Eigen::Index>(i));
          for (size_t i = 0; i < n; ++i) bisect(i);
          for (size_t i = 0; i < n; ++i) p(static_cast<Eigen::Index>(i)) = m_pressure[i];
          residualAll(p, r);
        }
      }
      for (size_t i = 0; i < n; ++i) {
        m_pressure[i] = p(static_cast<Eigen::Index>(i));
        sides[i].pressure = m_pressure[i];
      }
    }
    // Rates with the solved pressures.
    std::vector<double> dMass(n, 0.0), dEnthalpy(n, 0.0), dSoot(n, 0.0), outUpper(n, 0.0);
    double massIn = 0.0, massOut = 0.0, excessOut = 0.0, sootOut = 0.0;
    auto sootFraction = [&](size_t r) { return m_upper[r].mass > kTinyMass ? m_upper[r].soot / m_upper[r].mass : 0.0; };
    for (size_t i = 0; i < n; ++i) {
      double plume = 0.0;
      for (const auto& f : fires)
        if (static_cast<size_t>(f.room) == i)
          plume += plumeMassFlow(std::max(0.0, f.hrr_kw) * (1.0 - f.radiative_fraction), zI[i] - f.base_height_m, rhoA, tA);
      dMass[i] += plume + fuelMass[i];
      dEnthalpy[i] += kCp * tA * (plume + fuelMass[i]) + qGas[i];
      dSoot[i] += soot[i];
      massIn += fuelMass[i];
      double lu, ll, li;
      leak(i, m_pressure[i], lu, ll, li);
      dMass[i] -= lu;
      dEnthalpy[i] -= kCp * tU[i] * lu;
      dSoot[i] -= sootFraction(i) * lu;
      outUpper[i] += lu;
      massIn += li;
      massOut += lu + ll;
      excessOut += kCp * (tU[i] - tA) * lu;
      sootOut += sootFraction(i) * lu;
    }
    for (const Vent& v : vents) {
      const VentFlow f = ventFlow(sideOf(v.a), sideOf(v.b), v.zBottom, v.zTop, v.width, rhoA);
      // upper-layer gas moves upper → upper (or out); lower-layer and outside air only change the implied lower layers
      auto moveUpper = [&](int from, int to, double m) {
        if (m <= 0.0) return;
        const auto fr = static_cast<size_t>(from);
        const double y = sootFraction(fr);
        dMass[fr] -= m;
        dEnthalpy[fr] -= kCp * tU[fr] * m;
        dSoot[fr] -= y * m;
        outUpper[fr] += m;
        if (to >= 0) {
          const auto t = static_cast<size_t>(to);
          dMass[t] += m;
          dEnthalpy[t] += kCp * tU[fr] * m;
          dSoot[t] += y * m;
        } else {
          massOut += m;
          excessOut += kCp * (tU[fr] - tA) * m;
          sootOut += y * m;
        }
      };
      moveUpper(v.a, v.b, f.aUpperToB);
      if (v.b >= 0) moveUpper(v.b, v.a, f.bUpperToA);
      if (v.b < 0) {
        massOut += f.aLowerToB;
        massIn += f.bLowerToA;
      }
    }

    // Substep: bounded layer-volume change and upper-layer draining (explicit Euler stability).
    double h = std::min(remaining, m_options.max_substep_s);
    for (size_t i = 0; i < n; ++i) {
      const double roomVolume = m_area[i] * m_rooms[i].ceiling_height_m;
      const double dV = std::abs(dEnthalpy[i]) / (kCp * rhoA * tA);
      if (dV * h > 0.005 * roomVolume) h = 0.005 * roomVolume / dV;
      if (outUpper[i] > 0.0 && m_upper[i].mass > kTinyMass && outUpper[i] * h > 0.1 * m_upper[i].mass)
        h = 0.1 * m_upper[i].mass / outUpper[i];
    }
    h = std::min(remaining, std::max(h, 1e-4));
    for (size_t i = 0; i < n; ++i) {
      Layer& l = m_upper[i];
      l.mass = std::max(0.0, l.mass + h * dMass[i]);
      l.enthalpy = std::max(0.0, l.enthalpy + h * dEnthalpy[i]);
      l.soot = std::max(0.0, l.soot + h * dSoot[i]);
      if (l.mass <= kTinyMass) l = Layer{};
      m_totals.convective_energy_kj += h * (qGas[i] + qLoss[i]);
      m_totals.wall_loss_kj += h * qLoss[i];
      m_totals.soot_produced_kg += h * soot[i];
    }
    m_totals.mass_in_kg += h * massIn;
    m_totals.mass_out_kg += h * massOut;
    m_totals.excess_enthalpy_out_kj += h * excessOut;
    m_totals.soot_out_kg += h * sootOut;
    remaining -= h;
    m_time += h;
  }
  m_time = tEnd;
  updateStates();
}

}  // namespace bsvr::hazards
