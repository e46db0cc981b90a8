// The gains rule, through the engine on synthetic streams and on its own.

#include "rules/gains.h"

#include "rules/rule_sim.h"

namespace riderless::monitor {
namespace {

TEST(MonitorGains, GainsActiveScheduleSwapsAndRejections) {
  Sim sim;
  sim.Steps(10, P{});
  sim.Steps(10, P{.schedule = "tuned-2"});
  auto ev = sim.Find(Rule::kGains, "tuned-2");
  ASSERT_EQ(ev.size(), 1u) << sim.Dump();
  EXPECT_NE(ev[0].message.find("was 'paper-prototype'"), std::string::npos) << ev[0].message;

  bus::GainScheduleAck a;
  a.bicycle_id = 1;
  a.source_id = 22;
  a.request_id = 7;
  a.schedule_id = "broken";
  a.accepted = false;
  a.active_schedule_id = "tuned-2";
  a.reason = "K has 3 columns, expected 4";
  sim.engine().OnAck(a, sim.now());
  sim.Step(P{.schedule = "tuned-2"});
  EXPECT_EQ(sim.Current(Rule::kGains, "broken"), L::kWarn) << sim.Dump();
  ev = sim.Find(Rule::kGains, "broken");
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_NE(ev[0].message.find("K has 3 columns"), std::string::npos) << ev[0].message;
  EXPECT_EQ(ev[0].value, 7);
  a.schedule_id = "tuned-3";
  a.accepted = true;
  a.reason = "";
  sim.engine().OnAck(a, sim.now());
  sim.Step(P{.schedule = "tuned-3"});
  EXPECT_EQ(sim.Current(Rule::kGains, "tuned-3"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().acks, 2u);
}

TEST(MonitorGains, OnItsOwnARejectionClearsAfterItsHold) {
  MonitorConfig c;
  BicycleFacts facts{.bicycle_id = 1};
  Recorder out;
  GainsRule rule(c, facts, out);
  bus::GainScheduleAck a;
  a.schedule_id = "broken";
  a.accepted = false;
  rule.OnAck(a, 0);
  EXPECT_EQ(rule.Find("broken")->level(), L::kWarn);
  rule.Tick(c.gains.rejected_hold_ns - 1);
  EXPECT_EQ(rule.Worst(), L::kWarn);
  rule.Tick(c.gains.rejected_hold_ns);
  EXPECT_EQ(rule.Worst(), L::kOk);
  ASSERT_EQ(out.events.size(), 2u);
}

}  // namespace
}  // namespace riderless::monitor
