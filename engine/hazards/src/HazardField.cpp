// Fire and smoke stepped together, with a history for point queries at past times.
#include "bsvr/hazards/HazardField.h"

#include <algorithm>
#include <cmath>

namespace bsvr::hazards {
namespace {
bool insidePolygon(const std::vector<glm::dvec2>& poly, double x, double y) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) inside = !inside;
  }
  return inside;
}

RoomState lerp(const RoomState& a, const RoomState& b, double s) {
  auto mix = [s](double x, double y) { return x + (y - x) * s; };
  RoomState r = s < 0.5 ? a : b;
  r.layer_height_m = mix(a.layer_height_m, b.layer_height_m);
  r.upper_temperature_c = mix(a.upper_temperature_c, b.upper_temperature_c);
  r.upper_mass_kg = mix(a.upper_mass_kg, b.upper_mass_kg);
  r.upper_volume_m3 = mix(a.upper_volume_m3, b.upper_volume_m3);
  r.soot_mass_kg = mix(a.soot_mass_kg, b.soot_mass_kg);
  r.soot_density_kg_m3 = mix(a.soot_density_kg_m3, b.soot_density_kg_m3);
  r.extinction_per_m = mix(a.extinction_per_m, b.extinction_per_m);
  r.floor_pressure_pa = mix(a.floor_pressure_pa, b.floor_pressure_pa);
  r.layer_flux_kw_m2 = mix(a.layer_flux_kw_m2, b.layer_flux_kw_m2);
  return r;
}
}  // namespace

int HazardField::locate(const glm::dvec3& p) const {
  if (m_locator) return m_locator(p);
  const auto& rooms = m_smoke.rooms();
  if (rooms.size() == 1 && rooms[0].polygon.empty()) return 0;
  for (size_t i = 0; i < rooms.size(); ++i) {
    const auto& r = rooms[i];
    if (r.polygon.empty()) continue;
    if (p.z >= r.floor_z - 1e-9 && p.z <= r.floor_z + r.ceiling_height_m + 1e-9 && insidePolygon(r.polygon, p.x, p.y))
      return static_cast<int>(i);
  }
  return -1;
}

core::Result<HazardField> HazardField::create(FireModel fires, SmokeModel smoke, RoomLocator locator) {
  HazardField h;
  h.m_fires = std::move(fires);
  h.m_smoke = std::move(smoke);
  h.m_locator = std::move(locator);
  for (const auto& f : h.m_fires.fires())
    if (h.locate(f.desc().position) < 0)
      return core::fail("hazards::HazardField::create(): fire \"{}\" at ({}, {}, {}) lies in no room", f.desc().id,
                        f.desc().position.x, f.desc().position.y, f.desc().position.z);
  for (const auto& it : h.m_fires.items())
    if (h.locate(it.position) < 0)
      return core::fail("hazards::HazardField::create(): fuel item \"{}\" at ({}, {}, {}) lies in no room", it.id,
                        it.position.x, it.position.y, it.position.z);
  h.m_fires.setTime(h.m_smoke.time());
  h.m_times.push_back(h.m_smoke.time());
  h.m_history.push_back(h.m_smoke.states());
  return h;
}

core::Status HazardField::addFire(const FireDesc& fire) {
  if (locate(fire.position) < 0)
    return core::fail("hazards::HazardField::addFire(): fire '{}' at ({}, {}, {}) is in no room", fire.id, fire.position.x,
                      fire.position.y, fire.position.z);
  return m_fires.addFire(fire);
}

void HazardField::step(double dt) {
  const double t0 = m_smoke.time();
  const double tMid = t0 + 0.5 * dt;
  std::vector<RoomFire> roomFires;
  for (const auto& f : m_fires.fires()) {
    const double q = f.hrr(tMid);
    if (q <= 0.0) continue;
    const int room = locate(f.desc().position);
    if (room < 0) continue;
    RoomFire rf;
    rf.room = room;
    rf.hrr_kw = q;
    rf.radiative_fraction = f.desc().radiative_fraction;
    rf.mass_loss_rate_kg_s = f.massLossRate(tMid);
    rf.soot_rate_kg_s = f.sootProductionRate(tMid);
    rf.base_height_m = std::max(0.0, f.desc().position.z - m_smoke.rooms()[static_cast<size_t>(room)].floor_z);
    roomFires.push_back(rf);
  }
  m_smoke.step(dt, roomFires);
  m_fires.setTime(t0);
  m_fires.step(dt);
  m_times.push_back(m_smoke.time());
  m_history.push_back(m_smoke.states());
}

RoomState HazardField::roomAt(int room, double t) const {
  BSVR_ASSERT(room >= 0 && static_cast<size_t>(room) < m_smoke.rooms().size(), "HazardField::roomAt(): bad room");
  const auto r = static_cast<size_t>(room);
  t = std::clamp(t, m_times.front(), m_times.back());
  const auto it = std::upper_bound(m_times.begin(), m_times.end(), t);
  const size_t k = it == m_times.end() ? m_times.size() - 1 : static_cast<size_t>(it - m_times.begin());
  if (k == 0) return m_history[0][r];
  const double t0 = m_times[k - 1], t1 = m_times[k];
  const double s = t1 > t0 ? (t - t0) / (t1 - t0) : 1.0;
  RoomState out = lerp(m_history[k - 1][r], m_history[k][r], s);
  const SmokeOptions& o = m_smoke.options();
  out.visibility_m = out.extinction_per_m > 0.0 ? std::min(o.visibility_c / out.extinction_per_m, kClearVisibility)
                                                : kClearVisibility;
  const bool belowHead = out.layer_height_m < o.head_height_m;
  out.untenable_temperature = belowHead && out.upper_temperature_c >= o.tenable_temperature_c;
  out.untenable_visibility = belowHead && out.visibility_m < o.tenable_visibility_m;
  out.untenable_radiation = out.layer_flux_kw_m2 >= o.tenable_flux_kw_m2;
  return out;
}

PointConditions HazardField::at(const glm::dvec3& point, double t, int room) const {
  t = std::clamp(t, m_times.front(), m_times.back());
  PointConditions c;
  c.room = room >= 0 ? room : locate(point);
  const SmokeOptions& o = m_smoke.options();
  c.temperature_c = o.ambient_c;
  c.radiant_flux_kw_m2 = m_fires.radiantFlux(point, t);
  if (c.room >= 0) {
    const RoomState s = roomAt(c.room, t);
    const RoomDesc& r = m_smoke.rooms()[static_cast<size_t>(c.room)];
    c.layer_height_m = s.layer_height_m;
    c.in_smoke_layer = s.layer_height_m < r.ceiling_height_m && point.z - r.floor_z >= s.layer_height_m;
    if (c.in_smoke_layer) {
      c.temperature_c = s.upper_temperature_c;
      c.visibility_m = s.visibility_m;
    } else {
      c.radiant_flux_kw_m2 += s.layer_flux_kw_m2;  // the layer radiates down onto points beneath it
    }
  }
  c.untenable = (c.in_smoke_layer && c.temperature_c >= o.tenable_temperature_c) ||
                c.radiant_flux_kw_m2 >= o.tenable_flux_kw_m2 ||
                (c.in_smoke_layer && c.visibility_m < o.tenable_visibility_m);
  return c;
}

}  // namespace bsvr::hazards
