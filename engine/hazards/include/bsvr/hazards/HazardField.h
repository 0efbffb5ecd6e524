// engine/hazards: the fire-and-smoke conditions at a point and time, for the crowd. Owns a FireModel and a
// SmokeModel stepped together (fires are assigned to the room their position lies in), keeps a history of
// room states at every step, and answers point queries by interpolating that history in time.
#pragma once
#include <glm/vec3.hpp>

#include <functional>
#include <optional>
#include <vector>

#include "bsvr/core/Result.h"
#include "bsvr/hazards/Fire.h"
#include "bsvr/hazards/Smoke.h"

namespace bsvr::hazards {

// Which room a world point lies in (-1: none / outside). When the rooms have polygons and no locator is
// given, HazardField uses the polygons (point inside outline and floor_z <= z <= floor_z + ceiling).
using RoomLocator = std::function<int(const glm::dvec3&)>;

struct PointConditions {
  int room = -1;
  double temperature_c = 20.0;        // upper-layer temperature if the point is in the layer, else ambient
  double radiant_flux_kw_m2 = 0.0;    // point-source flux from all fires + the room's layer flux when below it
  double visibility_m = kClearVisibility;
  double layer_height_m = 0.0;        // room's interface above its floor (ceiling height before smoke)
  bool in_smoke_layer = false;
  bool untenable = false;             // any of: in the layer and ≥ 60 °C, flux ≥ 2.5 kW/m², in the layer and S < 10 m
};

class HazardField {
 public:
  // Errors: from SmokeModel::create, a fire whose position lies in no room (named) when the rooms are given.
  static core::Result<HazardField> create(FireModel fires, SmokeModel smoke, RoomLocator locator = {});

  void step(double dt);
  // A fire started during the run (a timeline script): same checks as FireModel::addFire, and it
  // must lie in a room.
  core::Status addFire(const FireDesc& fire);  // fires then smoke, recording the rooms' states at the new time
  double time() const { return m_smoke.time(); }

  // t is clamped to the recorded history [start, time()]; room < 0 looks the point up with the locator.
  PointConditions at(const glm::dvec3& point, double t, int room = -1) const;
  RoomState roomAt(int room, double t) const;  // interpolated in time

  const FireModel& fires() const { return m_fires; }
  const SmokeModel& smoke() const { return m_smoke; }
  int locate(const glm::dvec3& point) const;
  const std::vector<double>& historyTimes() const { return m_times; }

 private:
  FireModel m_fires;
  SmokeModel m_smoke;
  RoomLocator m_locator;
  std::vector<double> m_times;
  std::vector<std::vector<RoomState>> m_history;  // per time, per room
};

}  // namespace bsvr::hazards
