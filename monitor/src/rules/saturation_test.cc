// The saturation rule, through the engine on synthetic streams and on its own.

#include "rules/saturation.h"

#include "rules/rule_sim.h"

namespace riderless::monitor {
namespace {

TEST(MonitorSaturation, SaturationWarnsOnTheFirstAndAlarmsOnTheFractionOfTheLastSecond) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Step(P{.saturated = true});
  EXPECT_EQ(sim.Current(Rule::kSaturation, "controller"), L::kWarn) << sim.Dump();
  // Half of the last second at the limit: ERROR.
  for (int i = 0; i < 60; ++i) sim.Steps(1, P{.saturated = true});
  EXPECT_EQ(sim.Current(Rule::kSaturation, "controller"), L::kError) << sim.Dump();
  const auto ev = sim.Find(Rule::kSaturation, "controller");
  ASSERT_GE(ev.size(), 2u);
  EXPECT_EQ(ev[0].level, L::kWarn);
  EXPECT_EQ(ev[1].level, L::kError);
  EXPECT_GE(ev[1].value, 0.5);  // the fraction that crossed
  EXPECT_NE(ev[1].message.find("actuator limit"), std::string::npos) << ev[1].message;
  // Unsaturated again: ERROR steps down to WARN after a hold, and WARN to OK once the window
  // has emptied and another hold passed.
  sim.Steps(kWindowClear + kClear, P{});
  EXPECT_EQ(sim.Levels(Rule::kSaturation, "controller"), (std::vector<L>{L::kWarn, L::kError, L::kWarn, L::kOk}));
  EXPECT_EQ(sim.Current(Rule::kSaturation, "controller"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().saturated_commands, 61u);
}

// The rule alone, for bicycle 1 whose controller liveness knows as source 22.
struct LoneRule {
  MonitorConfig c;
  BicycleFacts facts{.bicycle_id = 1, .controller_source = 22};
  Recorder out;
  SaturationRule rule{c, facts, out};
  bus::Command cmd = [] {
    bus::Command saturated;
    saturated.saturated = true;
    return saturated;
  }();
};

TEST(MonitorSaturation, OnItsOwnCountsSaturatedCommands) {
  LoneRule t;
  auto& [c, facts, out, rule, cmd] = t;
  cmd.torque_unsaturated = 3.0;
  rule.OnCommand(cmd, 0);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].level, L::kWarn);  // warn_on_any
  EXPECT_EQ(out.events[0].source_id, 22u);   // the controller liveness knows
  EXPECT_EQ(out.summary.saturated_commands, 1u);
  EXPECT_EQ(rule.Worst(), L::kWarn);
}

// The plant's handshake repeats state 0 for half a second; fifty saturated answers to it are
// one period at the limit, not half of the window.
TEST(MonitorSaturation, RepeatedAnswersToOneStateCountOnce) {
  LoneRule t;
  auto& [c, facts, out, rule, cmd] = t;
  cmd.state_sequence_number = 0;
  for (int i = 0; i < 50; ++i) rule.OnCommand(cmd, i * c.period_ns);
  EXPECT_EQ(rule.Worst(), L::kWarn);
  EXPECT_EQ(out.summary.saturated_commands, 1u);
  // New states at the limit do count, one each.
  for (int i = 1; i <= 60; ++i) {
    cmd.state_sequence_number = static_cast<std::uint64_t>(i);
    rule.OnCommand(cmd, (50 + i) * c.period_ns);
  }
  EXPECT_EQ(rule.Worst(), L::kError);
  EXPECT_EQ(out.summary.saturated_commands, 61u);
}

}  // namespace
}  // namespace riderless::monitor
