// The liveness rule, through the engine on synthetic streams and on its own.

#include "rules/liveness.h"

#include "rules/rule_sim.h"

namespace riderless::monitor {
namespace {

TEST(MonitorLiveness, LivenessGoesStaleWithinAFewPeriodsWhenSamplesStop) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Silence(20);
  const auto plant = sim.Find(Rule::kLiveness, "plant");
  ASSERT_EQ(plant.size(), 2u) << sim.Dump();
  EXPECT_EQ(plant[0].level, L::kWarn);
  EXPECT_EQ(plant[1].level, L::kStale);
  EXPECT_LE(sim.PeriodOf(plant[1]) - 100, 11) << sim.Dump();
  EXPECT_NEAR(plant[1].value, 0.1, 0.011);  // seconds silent
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kStale);
  EXPECT_EQ(sim.engine().summary().worst, L::kStale);
}

TEST(MonitorLiveness, ControllerKilledIsStaleAndItsMissesAreCounted) {
  Sim sim;
  sim.Steps(100, P{});
  // The plant keeps going; no command arrives any more.
  sim.Steps(20, P{.latency_ns = -1, .send_command = false});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kStale) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk);
  EXPECT_EQ(sim.Current(Rule::kDeadline, "command"), L::kError) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().deadline_misses, 20u);
}

TEST(MonitorLiveness, NothingEverSeenIsStaleAfterTheStartupGrace) {
  Sim sim;
  sim.Silence(499);
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk);
  sim.Silence(2);
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kStale) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kStale);
}

TEST(MonitorLiveness, UncontrolledRunExpectsNoController) {
  MonitorConfig c;
  c.liveness.expect_controller = false;
  Sim sim(c);
  sim.Steps(600, P{.latency_ns = -1, .send_command = false});
  EXPECT_TRUE(sim.Alarms().empty()) << sim.Dump();
}

TEST(MonitorLiveness, PlantRestartIsDetectedByANewSourceId) {
  Sim sim;
  sim.Steps(100, P{.phi = -31 * kDeg});  // fallen
  sim.Silence(50);
  sim.RestartPlant();
  sim.Steps(10, P{.plant_source = 99});
  const auto ev = sim.Find(Rule::kLiveness, "plant");
  ASSERT_GE(ev.size(), 3u) << sim.Dump();
  EXPECT_EQ(ev.back().level, L::kWarn);
  EXPECT_NE(ev.back().message.find("restarted"), std::string::npos) << ev.back().message;
  EXPECT_EQ(ev.back().source_id, 99u);
  // A restarted plant is not fallen any more: the latch is cleared.
  sim.Steps(100, P{.plant_source = 99});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kOk) << sim.Dump();
  // And the restart warning clears after its hold.
  sim.Steps(300, P{.plant_source = 99});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk) << sim.Dump();
}

TEST(MonitorLiveness, RestartIsDetectedByASequenceGoingBack) {
  Sim sim;
  sim.Steps(100, P{});
  sim.RestartPlant();
  sim.Step(P{});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kWarn) << sim.Dump();
  EXPECT_NE(sim.Find(Rule::kLiveness, "plant").back().message.find("sequence"), std::string::npos);
}

TEST(MonitorLiveness, ControllerRestartIsDetected) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Steps(30, P{.latency_ns = -1, .send_command = false});
  sim.Steps(10, P{.controller_source = 23});
  const auto ev = sim.Find(Rule::kLiveness, "controller");
  ASSERT_FALSE(ev.empty());
  EXPECT_NE(ev.back().message.find("restarted"), std::string::npos) << sim.Dump();
}

TEST(MonitorLiveness, SecondSourceOnTheSameTopicIsAnError) {
  Sim sim;
  sim.Steps(100, P{});
  for (int i = 0; i < 20; ++i) {
    sim.Step(P{});
    sim.Step(P{.send_state = false, .controller_source = 77});
  }
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kError) << sim.Dump();
  const auto ev = sim.Find(Rule::kLiveness, "controller");
  ASSERT_FALSE(ev.empty());
  EXPECT_NE(ev[0].message.find("second controller"), std::string::npos) << ev[0].message;
  // The second one goes away: back to OK after the hold.
  sim.Steps(kClear, P{});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kOk) << sim.Dump();
}

TEST(MonitorLiveness, AnEndedRunIsNoFault) {
  Sim sim;
  sim.Steps(200, P{});
  // The plant's last state, said three times; then plant and controller go quiet.
  sim.Step(P{.send_command = false, .repeat_sequence = true, .run_ended = true});
  sim.Step(P{.send_command = false, .repeat_sequence = true, .run_ended = true});
  sim.Step(P{.send_command = false, .run_ended = true});
  sim.Silence(500);
  const auto ended = sim.Find(Rule::kLiveness, "plant");
  ASSERT_EQ(ended.size(), 1u) << sim.Dump();
  EXPECT_EQ(ended[0].level, L::kOk);
  EXPECT_NE(ended[0].message.find("ended its run"), std::string::npos) << sim.Dump();
  EXPECT_TRUE(sim.Find(Rule::kLiveness, "controller").empty()) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().worst, L::kOk) << sim.Dump();
  // The bus's own "no writer any more" is no news either once every run has ended.
  monitor::ReaderCounters matched, gone;
  matched.matched_writers = 1;
  sim.engine().OnReaderStatus("riderless/state", matched, sim.now());
  sim.engine().OnReaderStatus("riderless/state", gone, sim.now());
  EXPECT_EQ(sim.engine().CurrentWorst(), L::kOk) << sim.Dump();

  // The next run (a new plant process) is not a restart, and its silence is a fault again.
  sim.RestartPlant();
  sim.Steps(50, P{.plant_source = 12});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk) << sim.Dump();
  sim.Silence(50);
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kStale) << sim.Dump();
}

TEST(MonitorLiveness, FailsafeAndSpeedClampAreReported) {
  Sim sim;
  sim.Steps(10, P{.failsafe = true});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller-input"), L::kError) << sim.Dump();
  sim.Steps(10, P{.speed_clamped = true});
  EXPECT_EQ(sim.Current(Rule::kGains, "speed-range"), L::kWarn) << sim.Dump();
  sim.Steps(600, P{});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller-input"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kGains, "speed-range"), L::kOk) << sim.Dump();
}

TEST(MonitorLiveness, OnItsOwnTellsHowEachSampleArrived) {
  MonitorConfig c;
  BicycleFacts facts{.bicycle_id = 1};
  Recorder out;
  LivenessRule rule(c, facts, out, 0);
  bus::State s;
  s.source_id = 11;
  EXPECT_EQ(rule.ObserveState(s, 0), Arrival::kFirst);
  EXPECT_EQ(facts.plant_source, 11u);
  s.sequence_number = 1;
  EXPECT_EQ(rule.ObserveState(s, kPeriod), Arrival::kSame);
  s.source_id = 12;  // a second plant while the first still talks
  EXPECT_EQ(rule.ObserveState(s, kPeriod + 1), Arrival::kSecond);
  EXPECT_EQ(facts.plant_source, 11u);
  EXPECT_EQ(rule.Find("plant")->level(), L::kError);
  s.source_id = 11;
  s.run_ended = true;
  rule.OnState(s, Arrival::kSame, 2 * kPeriod);
  EXPECT_TRUE(facts.ended);
}

}  // namespace
}  // namespace riderless::monitor
