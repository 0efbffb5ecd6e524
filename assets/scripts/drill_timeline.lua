-- drill_timeline.lua: an example scenario timeline (the disaster reconfigured by a script).
--
--   5 s   earthquake "main_shock" (the scenario's earthquake of that name)
--  20 s   a fast t-squared fire of 1.5 MW at (4, 3, 0)
--  25 s   siren "s1" on, exit sign "sign_east" lit
--  60 s   door "d_corridor" closed (agents re-route)
--  every 10 s from 10 s: a log line with the agents still inside
--  when everyone is out (after the siren): siren off and a log line with the time.
-- Edit the ids to match the scenario's devices and doors.

at(5, function()
  start_earthquake("main_shock")
  log("earthquake")
end)

at(20, function()
  start_fire(4.0, 3.0, 0.0, "fast", 1500)
  log("fire")
end)

at(25, function()
  siren("s1", true)
  sign("sign_east", true)
end)

at(60, function()
  close_door("d_corridor")
end)

every(10, function()
  log(string.format("t = %.0f s: %d inside", time(), agents_inside()))
end)

when(function() return time() >= 25 and agents_inside() == 0 end, function()
  siren("s1", false)
  log(string.format("all out at %.1f s", time()))
end)
