#include "Scripts.h"

#include <glm/geometric.hpp>

#include <cmath>

#include "bsvr/core/Log.h"

namespace bsvr::scenario {

namespace {
const char* stateName(crowd::AgentState s) {
  switch (s) {
    case crowd::AgentState::Waiting: return "waiting";
    case crowd::AgentState::Moving: return "moving";
    case crowd::AgentState::Evacuated: return "evacuated";
    case crowd::AgentState::Trapped: return "trapped";
  }
  return "?";
}
glm::dvec2 centroid(const crowd::Ring& ring) {
  glm::dvec2 c(0.0);
  for (const glm::dvec2& p : ring) c += p;
  return ring.empty() ? c : c / static_cast<double>(ring.size());
}
}  // namespace

glm::dvec3 CrowdAgentApi::position() const { return glm::dvec3(agent().position, 0.0); }

std::optional<scripting::ExitInfo> CrowdAgentApi::nearestExit() const {
  const crowd::FloorField& f = m_world.crowd->field();
  std::vector<bool> open;
  for (int e = 0; e < f.exitCount(); ++e) open.push_back(m_world.crowd->exitOpen(e));
  const int e = f.nearestExit(agent().level, agent().position, open);
  if (e < 0) return std::nullopt;
  scripting::ExitInfo info;
  info.id = f.exit(e).id;
  info.pathDistance = f.distance(agent().level, agent().position, e);
  info.position = glm::dvec3(centroid(f.exit(e).polygon), 0.0);
  return info;
}

std::optional<double> CrowdAgentApi::pathDistance(double x, double y, int level) const {
  const auto key = std::make_tuple(level, std::lround(x * 2.0), std::lround(y * 2.0));
  auto it = m_world.pathFields.find(key);
  if (it == m_world.pathFields.end()) {
    auto field = m_world.crowd->field().fieldTo(level, {x, y});
    if (!field) return std::nullopt;
    it = m_world.pathFields.emplace(key, std::make_shared<crowd::ScalarRaster>(std::move(*field))).first;
  }
  if (level != agent().level) return std::nullopt;
  const double d = it->second->sample(agent().position);
  if (!std::isfinite(d) || d >= 1e8) return std::nullopt;
  return d;
}

std::vector<scripting::AlarmHeard> CrowdAgentApi::alarmsHeard() const {
  std::vector<scripting::AlarmHeard> out;
  const crowd::DeviceOptions& o = m_world.deviceOptions;
  for (const crowd::Siren& siren : m_world.declaredSirens) {
    if (!crowd::sirenSounding(siren, time())) continue;
    const double db = crowd::receivedLevelDb(m_world.crowd->field(), siren, agent().level,
                                             glm::dvec3(agent().position, o.earHeight), o.wallLossDb);
    if (db > o.ambientDb + o.marginDb) out.push_back({siren.id, db, siren.position});
  }
  // Sirens the scenario did not declare, switched on by the timeline, are heard everywhere.
  for (const auto& [id, on] : m_world.sirens)
    if (on) out.push_back({id, 0.0, glm::dvec3(0.0)});
  return out;
}

std::vector<scripting::SignView> CrowdAgentApi::visibleSigns() const {
  std::vector<scripting::SignView> out;
  for (const crowd::Signboard& sign : m_world.declaredSigns) {
    const crowd::SignView v = crowd::viewSign(m_world.crowd->field(), sign, agent().level, agent().position,
                                              m_world.deviceOptions, m_world.extinction, time());
    if (!v.perceivable()) continue;
    scripting::SignView s;
    s.id = sign.id;
    s.text = "EXIT";
    s.exit = sign.exitId;
    s.arrow = sign.arrow;
    s.position = sign.position;
    s.distance = v.distance;
    out.push_back(s);
  }
  return out;
}

scripting::HazardHere CrowdAgentApi::hazardHere() const {
  scripting::HazardHere h;
  if (!m_world.hazards) return h;
  const hazards::PointConditions pc = m_world.hazards->at(glm::dvec3(agent().position, 1.6), time());
  h.temperatureC = pc.temperature_c;
  h.visibilityM = pc.visibility_m;
  h.smokeLayerHeightM = pc.layer_height_m;
  return h;
}

std::vector<scripting::Neighbour> CrowdAgentApi::neighbours(double radius) const {
  std::vector<scripting::Neighbour> out;
  const crowd::Agent& me = agent();
  const auto& all = m_world.crowd->agents();
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (k == m_index || all[k].level != me.level || all[k].state == crowd::AgentState::Evacuated) continue;
    if (glm::length(all[k].position - me.position) <= radius)
      out.push_back({static_cast<scripting::AgentId>(k), glm::dvec3(all[k].position, 0.0), stateName(all[k].state)});
  }
  return out;
}

std::string CrowdAgentApi::state() const { return stateName(agent().state); }

core::Status CrowdAgentApi::goTo(double x, double y, std::optional<int> level) {
  if (level && *level != agent().level) return core::fail("go_to: level {} is not this agent's level {}", *level, agent().level);
  crowd::TargetOverride o;
  o.kind = crowd::TargetOverride::Kind::GoTo;
  o.point = {x, y};
  if (core::Status s = m_world.crowd->setOverride(m_index, o); !s) return s;
  m_world.crowd->startMovement(m_index);
  return {};
}

core::Status CrowdAgentApi::wait(double seconds) {
  if (!(seconds >= 0.0)) return core::fail("wait: {} s is not a duration", seconds);
  crowd::TargetOverride o;
  o.kind = crowd::TargetOverride::Kind::Wait;
  o.untilTime = time() + seconds;
  return m_world.crowd->setOverride(m_index, o);
}

core::Status CrowdAgentApi::wander(const std::vector<glm::dvec2>& area) {
  if (area.size() < 3) return core::fail("wander: the area needs at least 3 points");
  glm::dvec2 lo = area[0], hi = area[0];
  for (const glm::dvec2& p : area) lo = glm::min(lo, p), hi = glm::max(hi, p);
  std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y);
  for (int tries = 0; tries < 200; ++tries) {
    const glm::dvec2 p(ux(m_rng), uy(m_rng));
    if (crowd::pointInRing(area, p) && m_world.crowd->field().walkable(agent().level, p)) return goTo(p.x, p.y, std::nullopt);
  }
  return core::fail("wander: no walkable point found in the area");
}

core::Status CrowdAgentApi::follow(scripting::AgentId other) {
  crowd::TargetOverride o;
  o.kind = crowd::TargetOverride::Kind::Follow;
  o.followAgent = static_cast<int>(other);
  if (core::Status s = m_world.crowd->setOverride(m_index, o); !s) return s;
  m_world.crowd->startMovement(m_index);
  return {};
}

core::Status CrowdAgentApi::evacuate(const std::optional<std::string>& exit) {
  m_world.crowd->clearOverride(m_index);
  if (exit && !m_world.crowd->assignExit(m_index, m_world.crowd->field().exitIndex(*exit)))
    return core::fail("evacuate: '{}' is not an open exit this person can reach", *exit);
  m_world.crowd->startMovement(m_index);
  return {};
}

core::Status CrowdAgentApi::setSpeed(double v) {
  if (!(v >= 0.0 && v <= 5.0)) return core::fail("set_speed: {} m/s is outside 0..5", v);
  m_world.crowd->setDesiredSpeed(m_index, v);
  return {};
}

core::Status CrowdAgentApi::say(const std::string& text) {
  m_world.log.emplace_back(time(), agent().id + ": " + text);
  return {};
}

core::Status CrowdAgentApi::alert(double radius, const std::string& text) {
  for (const scripting::Neighbour& n : neighbours(radius)) {
    scripting::Event e;
    e.type = "told";
    e.source = agent().id;
    e.fromAgent = id();
    e.time = time();
    e.position = position();
    e.text = text;
    m_world.deliver(static_cast<std::size_t>(n.id), e);
  }
  return {};
}

core::Status ScenarioTimelineApi::startFire(const scripting::FireRequest& fire) {
  if (!m_world.hazards)
    return core::fail("start_fire: the scenario has no rooms for smoke and no fire model (add \"rooms\" or a fire)");
  hazards::FireDesc d;
  d.id = "timeline_fire" + std::to_string(++m_fires);
  d.position = fire.position;
  if (fire.growth == "custom") {
    d.growth = hazards::FireGrowth::Custom;
    d.alpha_kw_s2 = fire.alphaKwS2;
  } else {
    auto g = hazards::parseFireGrowth(fire.growth);
    if (!g) return g.error();
    d.growth = *g;
  }
  d.q_max_kw = fire.qMaxKw;
  d.start_s = m_world.hazards->time();
  return m_world.hazards->addFire(d);
}

core::Status ScenarioTimelineApi::siren(const std::string& id, bool on) {
  // A declared siren is switched and heard through the propagation model (DeviceSet).
  if (m_world.devices && m_world.crowd && m_world.devices->switchSiren(id, on, m_world.crowd->time())) return {};
  m_world.sirens[id] = on;
  if (!on || !m_world.crowd) return {};
  scripting::Event e;
  e.type = "alarm";
  e.source = id;
  e.time = m_world.crowd->time();
  for (std::size_t k = 0; k < m_world.crowd->agentCount(); ++k) m_world.deliver(k, e);
  return {};
}

core::Status ScenarioTimelineApi::sign(const std::string& id, bool lit, const std::optional<std::string>& text) {
  if (m_world.devices) {
    m_world.devices->setSignLit(id, lit);
    for (crowd::Signboard& s : m_world.declaredSigns)
      if (s.id == id) s.lit = lit;
  }
  m_world.signs[id] = {lit, text.value_or(m_world.signs[id].second)};
  return {};
}

core::Status ScenarioTimelineApi::closeDoor(const std::string& id) {
  if (!m_world.crowd || !m_world.crowd->closeExit(id)) return core::fail("close_door: '{}' is not an exit of the floor plan", id);
  return {};
}

core::Status ScenarioTimelineApi::openDoor(const std::string& id) {
  if (!m_world.crowd || !m_world.crowd->openExit(id)) return core::fail("open_door: '{}' is not an exit of the floor plan", id);
  return {};
}

void ScenarioTimelineApi::log(const std::string& text) {
  const double t = m_world.crowd ? m_world.crowd->time() : (m_world.hazards ? m_world.hazards->time() : 0.0);
  m_world.log.emplace_back(t, text);
  spdlog::info("timeline t={:.2f} s: {}", t, text);
}

int ScenarioTimelineApi::agentsInside() const {
  if (!m_world.crowd) return 0;
  const auto& s = m_world.crowd->stats();
  return static_cast<int>(s.waiting + s.moving);
}

int ScenarioTimelineApi::agentsEvacuated() const {
  return m_world.crowd ? static_cast<int>(m_world.crowd->stats().evacuated) : 0;
}

}  // namespace bsvr::scenario
