// The rule engine fed synthetic streams on a synthetic clock: no DDS, no sleeping.

#include "riderless/monitor/engine.h"

#include <cmath>
#include <numbers>
#include <string>
#include <ostream>
#include <vector>

#include <gtest/gtest.h>

#include "riderless/monitor/output.h"

namespace riderless::bus {
// Readable levels in failure messages.
inline void PrintTo(HealthLevel l, std::ostream* os) { *os << monitor::LevelName(l); }
}  // namespace riderless::bus

namespace riderless::monitor {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::int64_t kPeriod = 10'000'000;
constexpr std::int64_t kStart = 1'000'000'000'000;
// Periods for a level to come down: the default hold, and a one-second window plus the hold.
const int kClear = static_cast<int>(MonitorConfig{}.clear_hold_ns / kPeriod) + 10;
const int kWindowClear = 100 + kClear;

/// A plant and a controller for one bicycle, on the monitor's clock, one period per Step.
class Sim {
 public:
  explicit Sim(MonitorConfig c = {}, std::optional<std::uint32_t> only = 1)
      : engine_(c, kStart, only) {}

  struct Period {
    double phi = 0.01;
    bool saturated = false;
    std::int64_t latency_ns = 200'000;  // what the plant reports for the previous command
    std::int64_t compute_ns = 20'000;
    bool send_state = true;
    bool send_command = true;
    std::int64_t state_jitter_ns = 0;   // added to this state's sample time
    std::uint32_t plant_source = 11;
    std::uint32_t controller_source = 22;
    std::uint32_t bicycle = 1;
    const char* schedule = "paper-prototype";
    bool failsafe = false;
    bool speed_clamped = false;
    bool repeat_sequence = false;  // publish this sequence number again next period
    bool run_ended = false;        // the plant's last state
  };

  void Step(const Period& p) {
    if (p.send_state) {
      bus::State s;
      s.bicycle_id = p.bicycle;
      s.source_id = p.plant_source;
      s.sequence_number = seq_;
      s.sample_time_ns = plant_clock_ + p.state_jitter_ns;
      s.phi = p.phi;
      s.speed = 1.7;
      s.command_latency_ns = seq_ == 0 ? -1 : p.latency_ns;
      if (seq_ > 0 && (p.latency_ns < 0 || p.latency_ns > kPeriod)) {
        (p.latency_ns < 0 ? missing_ : late_)++;
      }
      s.commands_late = late_;
      s.commands_missing = missing_;
      s.actuator_limit = 1.5;
      s.run_ended = p.run_ended;
      engine_.OnState(s, now_);
    }
    if (p.send_command) {
      bus::Command c;
      c.bicycle_id = p.bicycle;
      c.source_id = p.controller_source;
      c.state_sequence_number = seq_;
      c.compute_time_ns = p.compute_ns;
      c.saturated = p.saturated;
      c.torque = p.saturated ? 1.5 : 0.1;
      c.torque_unsaturated = p.saturated ? 3.0 : 0.1;
      c.schedule_id = p.schedule;
      c.failsafe = p.failsafe;
      c.speed_clamped = p.speed_clamped;
      engine_.OnCommand(c, now_ + 300'000);
    }
    if (!p.repeat_sequence) ++seq_;
    plant_clock_ += kPeriod;
    now_ += kPeriod;
    engine_.Tick(now_);
    engine_.TakeEvents(events_);
  }
  void Steps(int n, const Period& p) {
    for (int i = 0; i < n; ++i) Step(p);
  }
  /// Time passes with nothing published.
  void Silence(int periods) { Steps(periods, Period{.send_state = false, .send_command = false}); }
  void RestartPlant() { seq_ = 0; }

  std::vector<Event> Find(Rule rule, std::string_view subject) const {
    std::vector<Event> out;
    for (const auto& e : events_) {
      if (e.rule == rule && e.subject == subject) out.push_back(e);
    }
    return out;
  }
  std::vector<Level> Levels(Rule rule, std::string_view subject) const {
    std::vector<Level> out;
    for (const auto& e : Find(rule, subject)) out.push_back(e.level);
    return out;
  }
  Level Current(Rule rule, std::string_view subject, std::uint32_t bicycle = 1) const {
    return engine_.CurrentLevel(bicycle, rule, subject);
  }
  /// Every event except the informational "active schedule" one.
  std::vector<Event> Alarms() const {
    std::vector<Event> out;
    for (const auto& e : events_) {
      if (!(e.rule == Rule::kGains && e.level == Level::kOk)) out.push_back(e);
    }
    return out;
  }
  std::string Dump() const {
    std::string s;
    for (const auto& e : events_) s += HumanLine(e, kStart) + "\n";
    return s;
  }
  /// Periods since the start of the simulation.
  std::int64_t PeriodOf(const Event& e) const { return (e.time_ns - kStart) / kPeriod; }

  Engine& engine() { return engine_; }
  const std::vector<Event>& events() const { return events_; }
  std::int64_t now() const { return now_; }

 private:
  Engine engine_;
  std::vector<Event> events_;
  std::uint64_t seq_ = 0;
  std::uint64_t late_ = 0, missing_ = 0;
  std::int64_t plant_clock_ = 5'000'000'000;  // the plant's clock is not the monitor's
  std::int64_t now_ = kStart;
};

using P = Sim::Period;
using L = Level;

TEST(MonitorEngine, HealthyStreamRaisesNothing) {
  Sim sim;
  sim.Steps(500, P{});
  EXPECT_TRUE(sim.Alarms().empty()) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().worst, L::kOk);
  EXPECT_EQ(sim.engine().summary().states, 500u);
  EXPECT_EQ(sim.engine().summary().commands, 500u);
  // The active schedule is announced once.
  ASSERT_EQ(sim.Find(Rule::kGains, "paper-prototype").size(), 1u) << sim.Dump();
}

TEST(MonitorEngine, SaturationWarnsOnTheFirstAndAlarmsOnTheFractionOfTheLastSecond) {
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

TEST(MonitorEngine, RollWarnsAlarmsAndLatchesFallen) {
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

TEST(MonitorEngine, RollRecoversWithHysteresis) {
  Sim sim;
  sim.Step(P{.phi = 16 * kDeg});
  sim.Steps(kClear, P{.phi = 10 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kWarn) << sim.Dump();
  sim.Steps(kClear, P{.phi = 0.5 * kDeg});
  EXPECT_EQ(sim.Current(Rule::kRoll, "plant"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.Levels(Rule::kRoll, "plant"), (std::vector<L>{L::kError, L::kWarn, L::kOk}));
}

TEST(MonitorEngine, HysteresisDoesNotFlap) {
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

TEST(MonitorEngine, LivenessGoesStaleWithinAFewPeriodsWhenSamplesStop) {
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

TEST(MonitorEngine, ControllerKilledIsStaleAndItsMissesAreCounted) {
  Sim sim;
  sim.Steps(100, P{});
  // The plant keeps going; no command arrives any more.
  sim.Steps(20, P{.latency_ns = -1, .send_command = false});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kStale) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk);
  EXPECT_EQ(sim.Current(Rule::kDeadline, "command"), L::kError) << sim.Dump();
  EXPECT_EQ(sim.engine().summary().deadline_misses, 20u);
}

TEST(MonitorEngine, NothingEverSeenIsStaleAfterTheStartupGrace) {
  Sim sim;
  sim.Silence(499);
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kOk);
  sim.Silence(2);
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kStale) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller"), L::kStale);
}

TEST(MonitorEngine, UncontrolledRunExpectsNoController) {
  MonitorConfig c;
  c.liveness.expect_controller = false;
  Sim sim(c);
  sim.Steps(600, P{.latency_ns = -1, .send_command = false});
  EXPECT_TRUE(sim.Alarms().empty()) << sim.Dump();
}

TEST(MonitorEngine, PlantRestartIsDetectedByANewSourceId) {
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

TEST(MonitorEngine, RestartIsDetectedByASequenceGoingBack) {
  Sim sim;
  sim.Steps(100, P{});
  sim.RestartPlant();
  sim.Step(P{});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "plant"), L::kWarn) << sim.Dump();
  EXPECT_NE(sim.Find(Rule::kLiveness, "plant").back().message.find("sequence"), std::string::npos);
}

TEST(MonitorEngine, ControllerRestartIsDetected) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Steps(30, P{.latency_ns = -1, .send_command = false});
  sim.Steps(10, P{.controller_source = 23});
  const auto ev = sim.Find(Rule::kLiveness, "controller");
  ASSERT_FALSE(ev.empty());
  EXPECT_NE(ev.back().message.find("restarted"), std::string::npos) << sim.Dump();
}

TEST(MonitorEngine, SecondSourceOnTheSameTopicIsAnError) {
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

TEST(MonitorEngine, LateCommandsAreDeadlineMisses) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Step(P{.latency_ns = 12'000'000});  // 12 ms > the 10 ms budget
  EXPECT_EQ(sim.Current(Rule::kDeadline, "command"), L::kWarn) << sim.Dump();
  sim.Steps(10, P{.latency_ns = 15'000'000});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "command"), L::kError) << sim.Dump();
  const auto ev = sim.Find(Rule::kDeadline, "command");
  ASSERT_EQ(ev.size(), 2u) << sim.Dump();
  EXPECT_NE(ev[0].message.find("12.000 ms"), std::string::npos) << ev[0].message;
  EXPECT_EQ(ev[1].value, 10);
  EXPECT_EQ(sim.engine().summary().deadline_misses, 11u);
  sim.Steps(kWindowClear + kClear, P{});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "command"), L::kOk) << sim.Dump();
}

TEST(MonitorEngine, GapsAndJitterInTheStateStream) {
  Sim sim;
  sim.Steps(100, P{});
  sim.Step(P{.state_jitter_ns = 6'000'000});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "state"), L::kWarn) << sim.Dump();
  sim.Steps(200, P{});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "state"), L::kOk) << sim.Dump();
  // States published but not seen: gaps in the sequence.
  for (int i = 0; i < 12; ++i) {
    sim.Step(P{});
    sim.Step(P{.send_state = false});
  }
  EXPECT_EQ(sim.Current(Rule::kDeadline, "state"), L::kError) << sim.Dump();
}

TEST(MonitorEngine, ThePlantsHandshakeIsNoGapInTheStateStream) {
  // The plant repeats state 0 once a period until a controller answers (here after 9
  // periods), then starts the run with state 0 again: no interval is 90 ms long.
  Sim sim;
  sim.Steps(9, P{.send_command = false, .repeat_sequence = true});
  sim.Step(P{.repeat_sequence = true});
  sim.Steps(300, P{});
  EXPECT_EQ(sim.Find(Rule::kDeadline, "state").size(), 0u) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kDeadline, "state"), L::kOk);
}

TEST(MonitorEngine, AnEndedRunIsNoFault) {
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

TEST(MonitorEngine, ABusWriterGoneBeforeTheRunEndedIsNews) {
  Sim sim;
  sim.Steps(20, P{});
  monitor::ReaderCounters matched, gone;
  matched.matched_writers = 1;
  sim.engine().OnReaderStatus("riderless/state", matched, sim.now());
  sim.engine().OnReaderStatus("riderless/state", gone, sim.now());
  EXPECT_EQ(sim.engine().CurrentWorst(), L::kWarn);
}

TEST(MonitorEngine, SlowComputeIsReported) {
  Sim sim;
  sim.Steps(10, P{.compute_ns = 2'000'000});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "compute"), L::kWarn) << sim.Dump();
  sim.Step(P{.compute_ns = 6'000'000});
  EXPECT_EQ(sim.Current(Rule::kDeadline, "compute"), L::kError);
  EXPECT_NEAR(sim.Find(Rule::kDeadline, "compute").back().value, 6e-3, 1e-12);
}

TEST(MonitorEngine, GainsActiveScheduleSwapsAndRejections) {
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

TEST(MonitorEngine, FailsafeAndSpeedClampAreReported) {
  Sim sim;
  sim.Steps(10, P{.failsafe = true});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller-input"), L::kError) << sim.Dump();
  sim.Steps(10, P{.speed_clamped = true});
  EXPECT_EQ(sim.Current(Rule::kGains, "speed-range"), L::kWarn) << sim.Dump();
  sim.Steps(600, P{});
  EXPECT_EQ(sim.Current(Rule::kLiveness, "controller-input"), L::kOk) << sim.Dump();
  EXPECT_EQ(sim.Current(Rule::kGains, "speed-range"), L::kOk) << sim.Dump();
}

TEST(MonitorEngine, BicyclesAreIndependentAndOthersAreIgnored) {
  Sim one;  // watches bicycle 1 only
  one.Steps(10, P{.bicycle = 2});
  EXPECT_EQ(one.engine().summary().ignored, 20u);
  EXPECT_EQ(one.engine().summary().states, 0u);

  Sim all(MonitorConfig{}, std::nullopt);
  for (int i = 0; i < 50; ++i) {
    all.Step(P{.phi = 0.01, .bicycle = 1});
  }
  all.Steps(5, P{.phi = 20 * kDeg, .bicycle = 2});
  EXPECT_EQ(all.Current(Rule::kRoll, "plant", 2), L::kError) << all.Dump();
  EXPECT_EQ(all.Current(Rule::kRoll, "plant", 1), L::kOk);
  EXPECT_EQ(all.engine().summary().bicycles, 2u);
}

TEST(MonitorEngine, SummaryCountsEveryEvent) {
  Sim sim;
  sim.Steps(50, P{});
  sim.Step(P{.phi = 20 * kDeg, .saturated = true});
  sim.Steps(200, P{});
  sim.Silence(20);
  const Summary& s = sim.engine().summary();
  std::array<std::array<std::uint64_t, kLevelCount>, kRuleCount> expected{};
  for (const auto& e : sim.events()) {
    ++expected[static_cast<std::size_t>(e.rule)][static_cast<std::size_t>(e.level)];
  }
  EXPECT_EQ(s.counts, expected);
  EXPECT_EQ(s.counts[static_cast<int>(Rule::kRoll)][static_cast<int>(L::kError)], 1u);
  EXPECT_EQ(s.counts[static_cast<int>(Rule::kSaturation)][static_cast<int>(L::kWarn)], 1u);
  EXPECT_EQ(s.worst, L::kStale);
  const auto j = SummaryJson(s, 2.5);
  EXPECT_EQ(j["worst_level"], "STALE");
  EXPECT_EQ(j["counts"]["roll"]["ERROR"], 1);
  EXPECT_EQ(j["counts"]["gains"].size(), 4u);
  EXPECT_EQ(j["exit_code"], 3);
}

TEST(MonitorEngine, EventJsonHasTheContractFields) {
  Sim sim;
  sim.Step(P{.phi = 20 * kDeg});
  const auto ev = sim.Find(Rule::kRoll, "plant");
  ASSERT_EQ(ev.size(), 1u);
  const auto j = EventJson(ev[0], kStart);
  for (const char* k : {"t", "rule", "level", "source", "value", "message"}) {
    EXPECT_TRUE(j.contains(k)) << k << " in " << j.dump();
  }
  EXPECT_EQ(j["rule"], "roll");
  EXPECT_EQ(j["level"], "ERROR");
  EXPECT_EQ(j["source"], "plant");
  EXPECT_NEAR(j["t"].get<double>(), 0.0, 1e-9);
}

TEST(MonitorEngine, ExitCodes) {
  EXPECT_EQ(ExitCode(L::kOk), 0);
  EXPECT_EQ(ExitCode(L::kWarn), 0);
  EXPECT_EQ(ExitCode(L::kError), 1);
  EXPECT_EQ(ExitCode(L::kStale), 3);
}

TEST(MonitorChannel, RaisesAtOnceAndLowersAfterTheHold) {
  Channel ch;
  EXPECT_TRUE(ch.Propose(L::kError, 0, 100));
  EXPECT_FALSE(ch.Propose(L::kWarn, 10, 100));
  EXPECT_FALSE(ch.Propose(L::kOk, 50, 100));
  EXPECT_TRUE(ch.Propose(L::kOk, 110, 100));
  EXPECT_EQ(ch.level(), L::kWarn);  // the highest proposed during the hold
  EXPECT_EQ(ch.previous(), L::kError);
  EXPECT_FALSE(ch.Propose(L::kOk, 150, 100));
  EXPECT_TRUE(ch.Propose(L::kOk, 250, 100));
  EXPECT_EQ(ch.level(), L::kOk);
}

TEST(MonitorSlidingWindow, CountsTheLastWindowOnly) {
  SlidingWindow w(1'000, 10);  // 100 bins
  for (int t = 0; t < 1'000; t += 10) w.Add(t, t % 20 == 0 ? 1 : 0, 1);
  EXPECT_EQ(w.total(), 100u);
  EXPECT_EQ(w.hits(), 50u);
  w.Advance(1'500);  // the window is now (500, 1500]: bins 51..99 are left
  EXPECT_EQ(w.total(), 49u);
  w.Advance(10'000);
  EXPECT_EQ(w.total(), 0u);
  EXPECT_EQ(w.fraction(), 0.0);
}

}  // namespace
}  // namespace riderless::monitor
