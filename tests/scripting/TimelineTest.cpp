// Scenario timelines: exact order of at/every/when, time() inside callbacks, errors that drop only the failing
// callback, the shipped drill timeline.
#include <gtest/gtest.h>

#include "FakeApis.h"
#include "TestSupport.h"
#include "bsvr/scripting/Timeline.h"

namespace bsvr::scripting {
namespace {

using test::FakeScenario;

std::unique_ptr<Timeline> make(const std::string& source, FakeScenario& api, const std::string& name = "tl.lua") {
  auto t = Timeline::fromSource(name, source, api);
  EXPECT_TRUE(t.ok()) << t.message();
  return t.ok() ? std::move(t).value() : nullptr;
}

const char* kOrderScript = R"(
at(3, function() log("A " .. time()) end)
at(1, function() log("B " .. time()) end)
every(2, function() log("C " .. time()) end)
at(2, function() log("D " .. time()) end)
at(2, function()
  log("E " .. time())
  at(time(), function() log("F " .. time()) end)   -- due now: runs in this same advance, after E
  at(2.5, function() log("G " .. time()) end)
end)
when(function() return time() >= 4.5 end, function() log("W " .. time()) end)
)";

TEST(Timeline, OrderIsExactForSmallSteps) {
  FakeScenario api;
  auto t = make(kOrderScript, api);
  ASSERT_TRUE(t);
  for (int i = 0; i <= 14; ++i) ASSERT_TRUE(t->advance(0.5 * i).ok());
  EXPECT_EQ(api.names(),
            (std::vector<std::string>{"log(B 1.0)", "log(C 2.0)", "log(D 2.0)", "log(E 2.0)", "log(F 2.0)",
                                      "log(G 2.5)", "log(A 3.0)", "log(C 4.0)", "log(W 4.5)", "log(C 6.0)"}));
  EXPECT_EQ(t->nextDue(), 8.0);
  EXPECT_EQ(t->pending(), 1u);  // the every()
}

TEST(Timeline, OneBigStepGivesTheSameTimedOrder) {
  FakeScenario api;
  auto t = make(kOrderScript, api);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->advance(7.0).ok());
  EXPECT_EQ(api.names(),
            (std::vector<std::string>{"log(B 1.0)", "log(C 2.0)", "log(D 2.0)", "log(E 2.0)", "log(F 2.0)",
                                      "log(G 2.5)", "log(A 3.0)", "log(C 4.0)", "log(C 6.0)", "log(W 7.0)"}));
  EXPECT_DOUBLE_EQ(t->time(), 7.0);
}

TEST(Timeline, WhenFiresOnceWhenConditionTurnsTrue) {
  FakeScenario api;
  auto t = make(
      "when(function() return agents_inside() == 0 end, function() siren('s1', false) end)\n"
      "when(function() return agents_evacuated() > 3 end, function() log('more than 3 out') end)\n",
      api);
  ASSERT_TRUE(t);
  for (int i = 0; i < 5; ++i) {
    api.m_evacuated = i * 2;
    api.m_inside = 10 - i * 2;
    ASSERT_TRUE(t->advance(i).ok());
  }
  api.m_inside = 0;
  ASSERT_TRUE(t->advance(6).ok());
  ASSERT_TRUE(t->advance(7).ok());
  ASSERT_EQ(api.m_calls.size(), 2u);
  EXPECT_EQ(api.m_calls[0].second, "log(more than 3 out)");
  EXPECT_EQ(api.m_calls[1].second, "siren(s1,off)");
  EXPECT_EQ(t->pending(), 0u);
}

TEST(Timeline, ActionsReachTheScenario) {
  FakeScenario api;
  auto t = make(
      "at(1, function()\n"
      "  start_earthquake('quake')\n"
      "  start_fire(1, 2, 0.5, 'fast', 2000)\n"
      "  start_fire(1, 2, 0, 0.05, 500)\n"
      "  siren('s1', true)\n"
      "  sign('sg1', true, 'EXIT ->')\n"
      "  sign('sg2', false)\n"
      "  close_door('d1')\n"
      "  open_door('d2')\n"
      "  local ok, message = close_door('missing')\n"
      "  log(tostring(ok) .. ': ' .. message)\n"
      "end)\n",
      api);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->advance(1.0).ok());
  EXPECT_EQ(api.names(),
            (std::vector<std::string>{"earthquake(quake)", "fire(1,2,0.5,fast,0,2000)", "fire(1,2,0,custom,0.05,500)",
                                      "siren(s1,on)", "sign(sg1,lit,EXIT ->)", "sign(sg2,dark)", "close(d1)",
                                      "open(d2)", "log(false: closeDoor(): no door 'missing')"}));
}

TEST(Timeline, ErrorsDropOnlyTheFailingCallback) {
  FakeScenario api;
  SandboxOptions options;
  options.instructionBudget = 100'000;
  auto t = Timeline::fromSource("tl.lua",
                                "at(1, function() log('one') end)\n"
                                "at(2, function() local x = nil; x.y = 1 end)\n"
                                "every(1, function() if time() >= 3 then while true do end end log('tick') end)\n"
                                "at(4, function() log('four') end)\n"
                                "when(function() error('bad condition') end, function() log('never') end)\n",
                                api, options);
  ASSERT_TRUE(t.ok()) << t.message();
  ASSERT_TRUE((*t)->advance(1.0).ok() == false);  // the when() condition fails at the first advance
  const core::Status second = (*t)->advance(2.0);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.message().find("tl.lua:2: attempt to index a nil value"), std::string::npos) << second.message();
  const core::Status third = (*t)->advance(5.0);
  ASSERT_FALSE(third.ok());
  EXPECT_NE(third.message().find("tl.lua:3: instruction budget"), std::string::npos) << third.message();
  EXPECT_EQ(api.names(), (std::vector<std::string>{"log(one)", "log(tick)", "log(tick)", "log(four)"}));
  ASSERT_EQ((*t)->errors().size(), 3u);
  EXPECT_EQ((*t)->errors()[0].line, 5);
  EXPECT_EQ((*t)->errors()[1].line, 2);
  EXPECT_EQ((*t)->errors()[2].line, 3);
  EXPECT_EQ((*t)->pending(), 0u);
}

TEST(Timeline, BadUse) {
  FakeScenario api;
  auto t = make("at(1, function() end)\n", api);
  ASSERT_TRUE(t);
  ASSERT_TRUE(t->advance(2.0).ok());
  const core::Status back = t->advance(1.0);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.message().find("time goes back from 2 to 1"), std::string::npos) << back.message();
  auto badEvery = Timeline::fromSource("e.lua", "every(0, function() end)\n", api);
  ASSERT_FALSE(badEvery.ok());
  EXPECT_NE(badEvery.message().find("e.lua:1: bad argument #1 to 'every' (period must be"), std::string::npos)
      << badEvery.message();
  auto badAt = Timeline::fromSource("a.lua", "\nat('soon', print)\n", api);
  ASSERT_FALSE(badAt.ok());
  EXPECT_NE(badAt.message().find("a.lua:2:"), std::string::npos) << badAt.message();
  auto blocked = Timeline::fromSource("b.lua", "at(1, function() os.exit(1) end)\n", api);
  ASSERT_TRUE(blocked.ok());
  const core::Status exitStatus = (*blocked)->advance(1.0);
  ASSERT_FALSE(exitStatus.ok());
  EXPECT_NE(exitStatus.message().find("b.lua:1: os.exit is not available"), std::string::npos) << exitStatus.message();
}

TEST(Timeline, ShippedDrill) {
  FakeScenario api;
  auto loaded = Timeline::load((bsvr::test::sourceDir() / "assets/scripts/drill_timeline.lua").string(), api);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  Timeline& t = **loaded;
  for (int i = 0; i <= 800; ++i) {
    api.m_now = 0.1 * i;
    if (api.m_now > 70.0) api.m_inside = 0;
    ASSERT_TRUE(t.advance(api.m_now).ok());
  }
  auto when = [&](const std::string& call) {
    for (const auto& [time, name] : api.m_calls)
      if (name == call) return time;
    return -1.0;
  };
  EXPECT_NEAR(when("earthquake(main_shock)"), 5.0, 0.1 + 1e-9);
  EXPECT_NEAR(when("fire(4,3,0,fast,0,1500)"), 20.0, 0.1 + 1e-9);
  EXPECT_NEAR(when("siren(s1,on)"), 25.0, 0.1 + 1e-9);
  EXPECT_NEAR(when("sign(sign_east,lit)"), 25.0, 0.1 + 1e-9);
  EXPECT_NEAR(when("close(d_corridor)"), 60.0, 0.1 + 1e-9);
  EXPECT_NEAR(when("siren(s1,off)"), 70.1, 0.1 + 1e-9);
  EXPECT_NEAR(when("log(t = 30 s: 10 inside)"), 30.0, 0.1 + 1e-9);
  EXPECT_GE(when("log(all out at 70.1 s)"), 70.0);
}

}  // namespace
}  // namespace bsvr::scripting
