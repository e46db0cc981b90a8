// The roll rule, through the engine on synthetic streams and on its own.

#include "rules/roll.h"

#include "rules/rule_sim.h"

namespace riderless::monitor {
namespace {

TEST(MonitorRoll, RollWarnsAlarmsAndLatchesFallen) {
  Sim sim;
  sim.Steps(10, P{.phi = 2 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kOk);
  sim.Step(P{.phi = -6 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kWarn);
  sim.Step(P{.phi = 16 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kError);
  sim.Step(P{.phi = -31 * kDeg});
  auto ev = sim.Find(Rule::kRoll, "plant");
  ASSERT_EQ(ev.size(), 3u) << sim.Dump();
  EXPECT_EQ(ev[0].level, L::kWarn);
  EXPECT_NEAR(ev[0].value, -6 * kDeg, 1e-12);  // signed φ that crossed, rad
  EXPECT_EQ(ev[1].level, L::kError);
  EXPECT_EQ(ev[2].level, L::kError);
  EXPECT_NE(ev[2].message.find("fallen"), std::string::npos) << ev[2].message;
  // Fallen is latched: a bicycle on the ground does not get up by itself.
  sim.Steps(200, P{.phi = 0});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kError);
  EXPECT_EQ(sim.Find(Rule::kRoll, "plant").size(), 3u) << sim.Dump();
}

TEST(MonitorRoll, RollRecoversWithHysteresis) {
  Sim sim;
  sim.Step(P{.phi = 16 * kDeg});
  sim.Steps(kClear, P{.phi = 10 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kWarn) << sim.Dump();
  sim.Steps(kClear, P{.phi = 0.5 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.Levels(Rule::kRoll, "plant"), (std::vector<L>{L::kError, L::kWarn, L::kOk}));
}

TEST(MonitorRoll, HysteresisDoesNotFlap) {
  Sim sim;
  // |φ| dithering across the 5° warn threshold every period for 5 s: one WARN, no flapping.
  for (int i = 0; i < 500; ++i) sim.Step(P{.phi = (i % 2 ? 5.4 : 4.6) * kDeg});
  EXPECT_EQ(sim.Levels(Rule::kRoll, "plant"), (std::vector<L>{L::kWarn})) << sim.Dump();
  // Well under the band, but only every other period: still no flapping (hold time).
  for (int i = 0; i < 500; ++i) sim.Step(P{.phi = (i % 2 ? 5.4 : 1.0) * kDeg});
  EXPECT_EQ(sim.Levels(Rule::kRoll, "plant"), (std::vector<L>{L::kWarn})) << sim.Dump();
  // Saturating one period in ten for 10 s: WARN throughout, never cleared and re-raised.
  for (int i = 0; i < 1000; ++i) sim.Step(P{.saturated = i % 10 == 0});
  EXPECT_EQ(sim.Levels(Rule::kSaturation, "controller"), (std::vector<L>{L::kWarn}))
      << sim.Dump();
}

TEST(MonitorRoll, OnItsOwnAlarmsAndLatchesTheFall) {
  MonitorConfig c;
  BicycleFacts facts{.bicycle_id = 3};
  Recorder out;
  RollRule rule(c, facts, out);
  bus::State s;
  s.source_id = 11;
  s.phi = 16 * kDeg;
  rule.OnState(s, Arrival::kFirst, 0);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].level, L::kError);
  EXPECT_EQ(out.events[0].bicycle_id, 3u);
  EXPECT_FALSE(facts.fallen);
  s.phi = -31 * kDeg;
  rule.OnState(s, Arrival::kSame, kPeriod);
  EXPECT_TRUE(facts.fallen);
  // A new plant clears the latch.
  s.phi = 0;
  rule.OnState(s, Arrival::kRestart, 2 * kPeriod);
  EXPECT_FALSE(facts.fallen);
}

}  // namespace
}  // namespace riderless::monitor
