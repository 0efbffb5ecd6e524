// scripting: scenario timeline scripts — the paper's "simple script applied to movable objects" that
// reconfigures the disaster. Owns one sandboxed Lua state whose top level registers
//   at(t, fn)            fn runs once at simulation time t
//   every(dt, fn[, t0])  fn runs at t0, t0 + dt, ... (t0 defaults to dt)
//   when(cond, fn)       cond() is checked at each advance() after the timed callbacks; fn runs once, the first
//                        time cond() is true
// and whose callbacks act through the abstract TimelineApi the scenario implements. Order is exact: timed
// callbacks run by due time, ties in registration order, each seeing time() = its due time.
#pragma once
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bsvr/core/Result.h"
#include "bsvr/scripting/Sandbox.h"

namespace bsvr::scripting {

struct FireRequest {
  glm::dvec3 position{0.0};
  std::string growth;      // "slow", "medium", "fast", "ultrafast", or "custom" with alphaKwS2
  double alphaKwS2 = 0.0;  // set when the script gives a number instead of a class
  double qMaxKw = 0.0;
};

// Lua side: start_earthquake(name), start_fire(x, y, z, growth, q_max) (growth a class name or α in kW/s²),
// siren(id, on), sign(id, lit[, text]), close_door(id), open_door(id), log(text); queries time(),
// agents_inside(), agents_evacuated(). Actions return true or false, message.
class TimelineApi {
 public:
  virtual ~TimelineApi() = default;
  virtual core::Status startEarthquake(const std::string& name) = 0;
  virtual core::Status startFire(const FireRequest& fire) = 0;
  virtual core::Status siren(const std::string& id, bool on) = 0;
  virtual core::Status sign(const std::string& id, bool lit, const std::optional<std::string>& text) = 0;
  virtual core::Status closeDoor(const std::string& id) = 0;
  virtual core::Status openDoor(const std::string& id) = 0;
  virtual void log(const std::string& text) = 0;
  virtual int agentsInside() const = 0;
  virtual int agentsEvacuated() const = 0;
};

class Timeline {
 public:
  struct Impl;

  // Loads the script and runs its top level (which registers the callbacks). `api` must outlive the Timeline.
  static core::Result<std::unique_ptr<Timeline>> load(const std::string& path, TimelineApi& api,
                                                      const SandboxOptions& options = {});
  static core::Result<std::unique_ptr<Timeline>> fromSource(const std::string& chunkName, const std::string& source,
                                                            TimelineApi& api, const SandboxOptions& options = {});
  ~Timeline();
  Timeline(const Timeline&) = delete;
  Timeline& operator=(const Timeline&) = delete;

  // Runs every callback due at or before t (t must not decrease), then the when() conditions. A callback or
  // condition that errors is dropped (recorded in errors()) and the rest still run; the first error of this
  // call is returned.
  core::Status advance(double t);

  double time() const;                    // the t of the last advance()
  std::optional<double> nextDue() const;  // earliest pending timed callback, nullopt when none
  std::size_t pending() const;            // timed callbacks and conditions not yet done
  const std::vector<ScriptError>& errors() const;
  const std::string& chunkName() const;

 private:
  explicit Timeline(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> m_impl;
};

}  // namespace bsvr::scripting
