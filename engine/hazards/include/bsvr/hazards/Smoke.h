// engine/hazards: smoke. Owns a two-zone model per room (the CFAST idea, simplified): each room has a hot,
// sooty upper layer over a lower layer. The fire plume (Zukoski's point-source plume, Zukoski, Kubota &
// Cetegen 1980, Fire Safety J. 3:107) entrains lower-layer air into the upper layer, which thickens so its
// interface descends; vertical openings (doors, windows) exchange gas driven by the hydrostatic pressure
// differences of the two-layer density profiles (Bernoulli orifice flow, Cd = 0.7), so the layer spills out
// above the neutral plane and fresh air comes in below it.
//
// Simplifications (stated so nobody mistakes them for CFAST): pressure is ambient for the thermodynamics
// (ρT = ρa·Ta in every layer, the rooms' few-Pa over-pressures only drive the vents); the lower layer stays at
// ambient temperature and clean (doorway jets do not mix into it); gas entering a room from another room's
// upper layer joins its upper layer, gas from a lower layer or outside its lower layer; wall heat loss is a
// fixed fraction of the convective heat release (heat_loss_fraction, 0 by default = conservative); every room
// has a small floor-level leak to the outside (leakage_area_m2) so that a closed room stays at ambient pressure
// as in Zukoski's closed-room filling solution; all floors of rooms are at their floor_z, openings are vertical.
//
// Time stepping: explicit, with adaptive substeps bounded so that no layer volume changes by more than 0.5 % of
// the room volume and no layer loses more than 10 % of its mass in one substep.
#pragma once
#include <glm/vec2.hpp>

#include <limits>
#include <string>
#include <vector>

#include "bsvr/core/Result.h"

namespace bsvr::hazards {

inline constexpr double kSootMassExtinction = 8700.0;  // Km, m²/kg (flaming combustion, Mulholland)
inline constexpr double kVisibilityReflecting = 3.0;   // C for reflecting signs
inline constexpr double kVisibilityLightEmitting = 8.0;
inline constexpr double kClearVisibility = 100.0;      // m: visibility reported for (nearly) soot-free gas

struct Opening {
  static constexpr int kOutside = -1;
  int to = kOutside;          // room index, or kOutside
  double width_m = 0.9;
  double sill_m = 0.0;        // bottom, above this room's floor
  double soffit_m = 2.0;      // top, above this room's floor
};

struct RoomDesc {
  std::string name;
  double floor_area_m2 = 0.0;        // used when polygon is empty
  std::vector<glm::dvec2> polygon;   // optional floor outline (x, y); its area replaces floor_area_m2
  double floor_z = 0.0;              // world elevation of the floor
  double ceiling_height_m = 2.5;
  double leakage_area_m2 = 0.01;     // floor-level leak to outside (see header comment)
  std::vector<Opening> openings;     // each opening is listed once, in either room
};

struct SmokeOptions {
  double ambient_c = 20.0;
  double heat_loss_fraction = 0.0;   // share of the convective HRR lost to walls and ceiling
  double head_height_m = 1.8;        // above the floor, for the tenability flags
  double tenable_temperature_c = 60.0;
  double tenable_flux_kw_m2 = 2.5;
  double tenable_visibility_m = 10.0;
  double visibility_c = kVisibilityLightEmitting;  // which signs visibility is quoted for
  double max_substep_s = 0.05;
};

// A fire burning in a room during a step (the caller maps fires to rooms).
struct RoomFire {
  int room = 0;
  double hrr_kw = 0.0;
  double radiative_fraction = 0.3;   // the plume and the layer get (1 − χr)·Q
  double mass_loss_rate_kg_s = 0.0;  // pyrolysate added to the plume
  double soot_rate_kg_s = 0.0;
  double base_height_m = 0.0;        // flame base above the room's floor
};

struct RoomState {
  double layer_height_m = 0.0;       // interface above the floor (= ceiling height before any smoke)
  double upper_temperature_c = 20.0;
  double upper_mass_kg = 0.0;
  double upper_volume_m3 = 0.0;
  double soot_mass_kg = 0.0;
  double soot_density_kg_m3 = 0.0;   // in the upper layer
  double extinction_per_m = 0.0;     // K = Km·soot density
  double visibility_m = kClearVisibility;  // C/K with options.visibility_c, capped at kClearVisibility
  double floor_pressure_pa = 0.0;    // relative to outside ambient at the floor's elevation
  double layer_flux_kw_m2 = 0.0;     // radiation from the layer down to the floor, εσ(Tu⁴−Ta⁴), ε = 1−exp(−K·thickness)
  // Tenability (room-level, at head height): hot = layer below head height and ≥ 60 °C; smoky = layer below head
  // height and visibility < 10 m; radiant = layer flux ≥ 2.5 kW/m². Thresholds from SmokeOptions.
  bool untenable_temperature = false;
  bool untenable_visibility = false;
  bool untenable_radiation = false;
};

// Cumulative flows for conservation checks (all rooms together), kg and kJ (enthalpy above ambient).
struct SmokeTotals {
  double mass_in_kg = 0.0;         // from outside through openings and leaks, plus pyrolysate
  double mass_out_kg = 0.0;        // to outside
  double convective_energy_kj = 0.0;  // (1 − χr)·Q released into the gas before wall losses
  double wall_loss_kj = 0.0;
  double excess_enthalpy_out_kj = 0.0;  // c_p·m·(T − Ta) carried outside
  double soot_produced_kg = 0.0;
  double soot_out_kg = 0.0;
};

class SmokeModel {
 public:
  // Errors name the room and field: area <= 0 (or a degenerate polygon), ceiling <= 0, opening to an unknown
  // room or itself, width <= 0, sill >= soffit, soffit above the ceiling, negative leakage.
  static core::Result<SmokeModel> create(std::vector<RoomDesc> rooms, const SmokeOptions& options = {});

  // Advances by dt with the fires held constant over the step (substeps inside). Fires with room out of
  // range are ignored with an assertion (programmer error).
  void step(double dt, const std::vector<RoomFire>& fires);
  double time() const { return m_time; }
  void setTime(double t) { m_time = t; }

  const std::vector<RoomDesc>& rooms() const { return m_rooms; }
  const RoomState& room(int i) const { return m_states[static_cast<size_t>(i)]; }
  const std::vector<RoomState>& states() const { return m_states; }
  const SmokeOptions& options() const { return m_options; }
  const SmokeTotals& totals() const { return m_totals; }
  double roomArea(int i) const { return m_area[static_cast<size_t>(i)]; }
  // Gas mass in room i (both layers), kg; with totals() this closes the mass balance.
  double roomGasMass(int i) const;
  // Excess enthalpy c_p·m_u·(Tu − Ta) of the upper layer, kJ.
  double upperExcessEnthalpy(int i) const;

 private:
  struct Layer {
    double mass = 0.0;      // kg
    double enthalpy = 0.0;  // kJ, c_p·m·T (absolute)
    double soot = 0.0;      // kg
  };
  void updateStates();
  std::vector<RoomDesc> m_rooms;
  std::vector<double> m_area;
  std::vector<Layer> m_upper;
  std::vector<RoomState> m_states;
  std::vector<double> m_pressure;  // per room floor pressure, Pa
  SmokeOptions m_options;
  SmokeTotals m_totals;
  double m_time = 0.0;
};

}  // namespace bsvr::hazards
