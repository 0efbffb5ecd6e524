// engine/hazards: fires. Owns the heat release rate of a fire (t-squared growth to a maximum, an optional
// decay), point-source radiation from burning fires (q = χr·Q / (4πR²), Modak's point-source model as in the
// SFPE Handbook), and fuel items that ignite when the flux they receive exceeds their critical heat flux and
// then burn as fires themselves (spread), losing mass at Q / ΔHc.
//
// Units: kW, kW/m², kJ, MJ/kg (ΔHc), kg, s, metres in the world frame (+z up).
#pragma once
#include <glm/vec3.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::hazards {

// Standard t-squared growth classes (NFPA 72 / NFPA 92): α = 0.00293, 0.01172, 0.0469, 0.1876 kW/s².
enum class FireGrowth { Slow, Medium, Fast, UltraFast, Custom };
double growthAlpha(FireGrowth growth);  // kW/s²; Custom has none (asserts)
// "slow" | "medium" | "fast" | "ultrafast" (also "ultra-fast", "ultra_fast").
core::Result<FireGrowth> parseFireGrowth(std::string_view text);

// Decay after the fuel is mostly consumed. With fuel_energy_mj > 0 the decay starts when 70 % of it has been
// released (EN 1991-1-2 Annex E) and releases the remaining 30 %: Linear ends at zero after 2·0.3E/Q_d,
// Exponential has time constant 0.3E/Q_d. Without fuel energy, decay_start_s (after the fire's start) and
// decay_time_s (linear duration / exponential time constant) give it explicitly. None with fuel_energy_mj > 0:
// the fire burns until all the fuel energy is released and then stops at once.
enum class FireDecay { None, Linear, Exponential };
core::Result<FireDecay> parseFireDecay(std::string_view text);  // "none" | "linear" | "exponential"

struct FireDesc {
  std::string id;
  glm::dvec3 position{0.0};  // base of the flames
  FireGrowth growth = FireGrowth::Medium;
  double alpha_kw_s2 = 0.0;  // used when growth == Custom
  double q_max_kw = 1000.0;
  double start_s = 0.0;      // world time of ignition
  FireDecay decay = FireDecay::None;
  double fuel_energy_mj = 0.0;  // 0: unlimited (no fuel-controlled decay)
  double decay_start_s = 0.0;   // after start_s; used when decay != None and fuel_energy_mj == 0
  double decay_time_s = 0.0;
  double radiative_fraction = 0.3;          // χr
  double soot_yield = 0.015;                // kg soot / kg fuel (wood ≈ 0.015, polyurethane ≈ 0.1)
  double heat_of_combustion_mj_kg = 20.0;   // ΔHc, effective
};

// One fire's heat release as a closed-form function of time (validated at construction).
class Fire {
 public:
  // Errors name the field: non-finite position, q_max_kw <= 0, alpha <= 0 (Custom), radiative_fraction
  // outside [0, 1), soot_yield < 0, heat_of_combustion <= 0, start_s not finite, decay without fuel energy
  // and without decay_time_s > 0, negative fuel energy.
  static core::Result<Fire> create(const FireDesc& desc);

  double hrr(double t) const;                 // kW, 0 before start
  double energyReleased(double t) const;      // kJ released up to t (exact integral of hrr)
  double massLossRate(double t) const;        // kg/s = Q / ΔHc
  double massBurnt(double t) const;           // kg
  double sootProductionRate(double t) const;  // kg/s = soot_yield · Q / ΔHc
  double decayStartTime() const { return m_decayStart; }  // world time; +inf when there is no decay
  double endTime() const;                     // world time when Q returns to 0 (+inf if it never does)
  const FireDesc& desc() const { return m_desc; }
  double alpha() const { return m_alpha; }

 private:
  FireDesc m_desc;
  double m_alpha = 0.0;
  double m_tMax = 0.0;         // time after start at which α t² reaches q_max (may exceed decay start)
  double m_decayStart = 0.0;   // world time
  double m_qDecay = 0.0;       // Q at decay start, kW
  double m_decayTime = 0.0;    // linear duration or exponential time constant, s
};

// A combustible object that can catch fire (furniture, curtains, ...).
struct FuelItem {
  std::string id;
  glm::dvec3 position{0.0};           // where it burns and receives flux (its centre)
  double critical_flux_kw_m2 = 15.0;  // ignition threshold: ~10 thin/soft fuels, ~12.5 wood (piloted), 15–20 plastics
  double ignition_hold_s = 1.0;       // flux must stay above the threshold this long (crude thermal lag)
  FireGrowth growth = FireGrowth::Medium;
  double alpha_kw_s2 = 0.0;
  double q_max_kw = 500.0;
  double mass_kg = 10.0;              // fuel energy = mass·ΔHc; burns out with a linear decay
  double heat_of_combustion_mj_kg = 20.0;
  double radiative_fraction = 0.3;
  double soot_yield = 0.015;
};

struct IgnitionEvent {
  double time_s = 0.0;
  int item = -1;          // index into the FireModel's items
  std::string item_id;
  double flux_kw_m2 = 0.0;  // received flux when it ignited
};

struct Bounds3 {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
};

// Fires plus fuel items, advanced with a fixed step. Radiation uses R = max(distance, kMinRadiationDistance)
// since the point-source model is meaningless inside the flame.
class FireModel {
 public:
  static constexpr double kMinRadiationDistance = 0.25;  // m

  // Errors: a fire/item outside `bounds` (when given) or with a non-finite position, q_max <= 0, mass <= 0,
  // critical flux <= 0, duplicate ids — each naming the fire/item id and the field.
  static core::Result<FireModel> create(const std::vector<FireDesc>& fires, const std::vector<FuelItem>& items,
                                        const std::optional<Bounds3>& bounds = std::nullopt);
  // A fire started later (scenario/script); same checks.
  core::Status addFire(const FireDesc& fire);

  // Advances to time() + dt: flux at every unburnt item from the fires burning at the new time; an item whose
  // flux has stayed >= critical for ignition_hold_s ignites at that time (its fire starts then).
  void step(double dt);
  double time() const { return m_time; }
  void setTime(double t) { m_time = t; }  // before the first step: the simulation's start time

  // Sum over fires (started at or before t, including ignited items) of χr·Q(t)/(4πR²), kW/m².
  double radiantFlux(const glm::dvec3& point, double t) const;
  double totalHrr(double t) const;

  // All fires: the given ones first, then one per ignited item, in ignition order.
  const std::vector<Fire>& fires() const { return m_fires; }
  const std::vector<FuelItem>& items() const { return m_items; }
  const std::vector<IgnitionEvent>& events() const { return m_events; }
  bool ignited(int item) const;
  double ignitionTime(int item) const;      // +inf if not ignited
  double burntFraction(int item, double t) const;  // burnt mass / mass, in [0, 1]
  double remainingMass(int item, double t) const;  // kg
  int fireOfItem(int item) const;           // index into fires(), -1 if not ignited

 private:
  core::Status validateFire(const FireDesc& fire) const;
  std::vector<Fire> m_fires;
  std::vector<FuelItem> m_items;
  std::vector<int> m_itemFire;           // per item: index into m_fires or -1
  std::vector<double> m_exposureStart;   // per item: time the flux first exceeded critical, NaN if not now
  std::vector<IgnitionEvent> m_events;
  std::optional<Bounds3> m_bounds;
  double m_time = 0.0;
};

}  // namespace bsvr::hazards
