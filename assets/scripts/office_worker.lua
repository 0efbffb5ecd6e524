-- office_worker.lua: an office worker who knows the building.
--
-- Before the alarm the worker works at the desk (waits). When alerted (hears a siren, gets an "alarm" or
-- "told" event, or sees fire or smoke) it first finishes its task: a pre-movement time drawn once per agent,
-- uniformly in [TASK_MIN_S, TASK_MAX_S] from the agent's seeded generator (cut short by fire or smoke). Then it
-- evacuates by the nearest exit (by path). While walking out it helps: a neighbour within HELP_RADIUS_M who is
-- still idle or in pre-movement is told once to leave (it gets a "told" event).
-- Memory: agent.memory.phase = "working" | "finishing" | "evacuating", .done_at (s), .helped[id] = true.

TASK_MIN_S = 30
TASK_MAX_S = 90
HELP_RADIUS_M = 3.0

local function alerted(agent, now, urgent)
  local m = agent.memory
  if m.phase ~= "working" then
    if urgent and m.phase == "finishing" then m.done_at = math.min(m.done_at, now) end
    return
  end
  m.phase = "finishing"
  m.done_at = urgent and now or now + m.task_s
  agent:wait(m.done_at - now)
end

function on_start(agent)
  local m = agent.memory
  m.phase = "working"
  m.task_s = TASK_MIN_S + (TASK_MAX_S - TASK_MIN_S) * math.random()
  m.helped = {}
  agent:wait(1e9)  -- at the desk until something happens
end

function on_event(agent, event)
  local urgent = event.type == "fire_seen" or event.type == "smoke"
  if event.type == "alarm" or event.type == "told" or urgent then
    alerted(agent, agent:time(), urgent)
  end
end

function on_tick(agent, dt)
  local m = agent.memory
  local now = agent:time()
  if m.phase == "working" then
    if #agent:alarms_heard() > 0 then alerted(agent, now, false) end
    return
  end
  if m.phase == "finishing" then
    if now < m.done_at then return end
    m.phase = "evacuating"
    local exit = agent:nearest_exit()
    if exit then agent:evacuate(exit.id) else agent:evacuate() end
    return
  end
  -- Evacuating: tell the neighbours who have not started yet.
  for _, n in ipairs(agent:neighbours(HELP_RADIUS_M)) do
    if not m.helped[n.id] and (n.state == "idle" or n.state == "premovement") then
      m.helped[n.id] = true
      agent:alert(HELP_RADIUS_M, "alarm, leave the building")
    end
  end
end
