// The monitor's period logic on scripted arrivals and a recording output: no DDS, no
// sleeping. The clock moves only when the loop sleeps to its next period; each scripted
// sample is taken at its own monitor time, as the reader threads take them.

#include "riderless/monitor/monitor_loop.h"

#include <algorithm>
#include <deque>
#include <numbers>
#include <ostream>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <gtest/gtest.h>

#include "riderless/monitor/output.h"

namespace riderless::bus {
// Readable levels in failure messages.
inline void PrintTo(HealthLevel l, std::ostream* os) { *os << monitor::LevelName(l); }
}  // namespace riderless::bus

namespace riderless::monitor {
namespace {

constexpr std::int64_t kPeriod = 10'000'000;
constexpr std::int64_t kStart = 1'000'000'000'000;  // the monitor's clock at its start
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::uint32_t kMonitorSource = 77;

/// Samples scheduled at monitor times; a sleep moves the clock and makes what is due taken.
class ScriptedInputs final : public MonitorInputs {
 public:
  void SleepUntil(std::int64_t t_ns) override {
    sleeps.push_back(t_ns);
    now = std::max(now, t_ns) + wake_late_ns;
  }
  std::span<const Taken<bus::State>> TakeStates() override {
    const auto taken = Due(states, taken_states_);
    if (last_state_after_take) {
      states.push_front({now + 1, *last_state_after_take});
      state_status = {};
      last_state_after_take.reset();
    }
    return taken;
  }
  std::span<const Taken<bus::PlantStatus>> TakeStatuses() override {
    return Due(statuses, taken_statuses_);
  }
  std::span<const Taken<bus::Command>> TakeCommands() override {
    return Due(commands, taken_commands_);
  }
  std::span<const Taken<bus::GainScheduleAck>> TakeAcks() override {
    return Due(acks, taken_acks_);
  }
  ReaderCounters StateReaderStatus() override { return state_status; }
  ReaderCounters CommandReaderStatus() override { return command_status; }
  std::int64_t NowNs() override { return now; }

  std::deque<Taken<bus::State>> states;
  std::deque<Taken<bus::PlantStatus>> statuses;
  std::deque<Taken<bus::Command>> commands;
  std::deque<Taken<bus::GainScheduleAck>> acks;
  ReaderCounters state_status, command_status;
  std::int64_t now = kStart;
  std::int64_t wake_late_ns = 0;  ///< how late each sleep wakes
  /// Arrives just after the next take of states, its writer unmatching with it: a plant's
  /// last state and its exit as a reader meets them between two reads of one period.
  std::optional<bus::State> last_state_after_take;
  std::vector<std::int64_t> sleeps;

 private:
  template <class T>
  std::span<const Taken<T>> Due(std::deque<Taken<T>>& script, std::vector<Taken<T>>& taken) {
    taken.clear();
    while (!script.empty() && script.front().t <= now) {
      taken.push_back(script.front());
      script.pop_front();
    }
    return taken;
  }
  std::vector<Taken<bus::State>> taken_states_;
  std::vector<Taken<bus::PlantStatus>> taken_statuses_;
  std::vector<Taken<bus::Command>> taken_commands_;
  std::vector<Taken<bus::GainScheduleAck>> taken_acks_;
};

class RecordingOutputs final : public MonitorOutputs {
 public:
  void OnPeriod(const MonitorPeriod& p) override {
    ++periods;
    states_seen += p.states.size();
    statuses_seen += p.statuses.size();
    commands_seen += p.commands.size();
    events.insert(events.end(), p.events.begin(), p.events.end());
    health_before_period.push_back(health.size());
    last_period_events = p.events.size();
    worst = p.worst;
  }
  bool WriteHealth(const bus::Health& h) override {
    health.push_back(h);
    return accept;
  }
  std::vector<bus::Health> health;
  std::vector<Event> events;
  std::vector<std::size_t> health_before_period;  // what was written before each OnPeriod
  std::size_t last_period_events = 0;
  int periods = 0;
  std::size_t states_seen = 0, statuses_seen = 0, commands_seen = 0;
  Level worst = Level::kOk;
  bool accept = true;
};

/// What one plant and its controller publish in a period.
struct P {
  double phi = 0.01;
  bool state = true;      // the plant's state arrives
  bool command = true;    // the controller's answer arrives
  bool saturated = false;
  bool run_ended = false;
  std::uint32_t bicycle = 1;
  std::int64_t latency_ns = 400'000;  // what the plant reports of the last answer; -1: none
};

class MonitorLoopTest : public ::testing::Test {
 protected:
  explicit MonitorLoopTest(std::optional<std::uint32_t> only = 1) : only_(only) {}

  MonitorLoop& Loop() {
    if (!loop_) {
      loop_.emplace(MonitorLoopOptions{.config = config,
                                       .start_ns = kStart,
                                       .bicycle_id = only_,
                                       .source_id = kMonitorSource,
                                       .end_ns = end_ns},
                    in, out);
    }
    return *loop_;
  }
  /// The monitor time the next RunOnce ticks at (no late wakes).
  std::int64_t NextTick() const { return kStart + (periods_ + 1) * kPeriod; }

  /// One period: what `p` says arrives 2 ms into it (the command 300 µs later), then the
  /// loop runs it. The plant's sequence and clock advance whether or not the state is seen.
  void Step(const P& p = {}) {
    Stream& s = streams_[p.bicycle];
    const std::int64_t at = NextTick() - kPeriod + 2'000'000;
    if (p.state) {
      bus::State st;
      st.bicycle_id = p.bicycle;
      st.source_id = 10 + p.bicycle;
      st.sequence_number = s.seq;
      st.sample_time_ns = s.plant_clock;
      st.phi = p.phi;
      st.speed = 1.7;
      st.command_latency_ns = s.seq == 0 ? -1 : p.latency_ns;
      st.run_ended = p.run_ended;
      in.states.push_back({at, st});
    }
    if (p.command) {
      bus::Command c;
      c.bicycle_id = p.bicycle;
      c.source_id = 20 + p.bicycle;
      c.state_sequence_number = s.seq;
      c.compute_time_ns = 20'000;
      c.saturated = p.saturated;
      c.torque = p.saturated ? 1.5 : 0.1;
      c.torque_unsaturated = p.saturated ? 3.0 : 0.1;
      c.schedule_id = "paper-prototype";
      in.commands.push_back({at + 300'000, c});
    }
    ++s.seq;
    s.plant_clock += kPeriod;
    Run();
  }
  void Steps(int n, const P& p = {}) {
    for (int i = 0; i < n; ++i) Step(p);
  }
  /// Periods with nothing arriving.
  void Silence(int n) { Steps(n, P{.state = false, .command = false}); }
  bool Run() {
    ++periods_;
    return Loop().RunOnce();
  }

  /// The Health published for `rule` and `subject` (of any bicycle), in order.
  std::vector<bus::Health> Published(std::string_view rule, std::string_view subject) const {
    std::vector<bus::Health> r;
    for (const auto& h : out.health) {
      if (h.rule == rule && h.subject == subject) r.push_back(h);
    }
    return r;
  }
  std::vector<Level> Levels(std::string_view rule, std::string_view subject) const {
    std::vector<Level> r;
    for (const auto& h : Published(rule, subject)) r.push_back(h.level);
    return r;
  }
  /// Every Health above OK.
  std::vector<bus::Health> Alarms() const {
    std::vector<bus::Health> r;
    for (const auto& h : out.health) {
      if (h.level != Level::kOk) r.push_back(h);
    }
    return r;
  }
  std::string Dump() const {
    std::string s;
    for (const auto& e : out.events) s += HumanLine(e, kStart) + "\n";
    return s;
  }
  std::int64_t PeriodOf(const bus::Health& h) const { return (h.time_ns - kStart) / kPeriod; }

  MonitorConfig config;
  std::int64_t end_ns = std::numeric_limits<std::int64_t>::max();
  ScriptedInputs in;
  RecordingOutputs out;

 private:
  struct Stream {
    std::uint64_t seq = 0;
    std::int64_t plant_clock = 5'000'000'000;  // the plant's clock is not the monitor's
  };
  std::optional<std::uint32_t> only_;
  std::optional<MonitorLoop> loop_;
  std::unordered_map<std::uint32_t, Stream> streams_;
  std::int64_t periods_ = 0;
};

class MonitorLoopFleetTest : public MonitorLoopTest {
 protected:
  MonitorLoopFleetTest() : MonitorLoopTest(std::nullopt) {}
};

TEST_F(MonitorLoopTest, AHealthyTenMillisecondStreamRaisesNothing) {
  Steps(300);
  EXPECT_TRUE(Alarms().empty()) << Dump();
  EXPECT_EQ(Loop().summary().states, 300u);
  EXPECT_EQ(Loop().summary().commands, 300u);
  EXPECT_EQ(Loop().summary().worst, Level::kOk);
  EXPECT_EQ(out.periods, 300);
  EXPECT_EQ(out.states_seen, 300u);
  EXPECT_EQ(out.commands_seen, 300u);
  // What it did publish (the schedule in force) is the monitor's, and every event became a
  // Health sample.
  EXPECT_EQ(out.health.size(), out.events.size());
  for (const auto& h : out.health) EXPECT_EQ(h.source_id, kMonitorSource);
}

TEST_F(MonitorLoopTest, SleepsToAbsolutePeriodStartsSoLateWakesDoNotAddUp) {
  in.wake_late_ns = 3'000'000;  // every wake 3 ms late
  Silence(4);
  ASSERT_EQ(in.sleeps.size(), 4u);
  for (std::size_t i = 0; i < in.sleeps.size(); ++i) {
    EXPECT_EQ(in.sleeps[i], kStart + static_cast<std::int64_t>(i + 1) * kPeriod);
  }
}

TEST_F(MonitorLoopTest, EveryLevelChangeIsPublishedAsHealthAfterItIsReported) {
  Steps(50);
  Step(P{.phi = 20 * kDeg});  // past the 15° error bound
  ASSERT_EQ(out.health.size(), out.events.size());
  for (std::size_t i = 0; i < out.events.size(); ++i) {
    const Event& e = out.events[i];
    const bus::Health& h = out.health[i];
    EXPECT_EQ(h.bicycle_id, e.bicycle_id);
    EXPECT_EQ(h.source_id, kMonitorSource) << "the monitor's, not the subject's";
    EXPECT_EQ(h.time_ns, e.time_ns);
    EXPECT_EQ(h.rule, RuleName(e.rule));
    EXPECT_EQ(h.level, e.level);
    EXPECT_EQ(h.subject, e.subject);
    EXPECT_EQ(h.value, e.value);
    EXPECT_EQ(h.message, e.message);
  }
  // The period's events reached the log (OnPeriod) before any of its Health was written.
  ASSERT_GE(out.last_period_events, 1u);
  EXPECT_EQ(out.health_before_period.back(), out.health.size() - out.last_period_events);
}

TEST_F(MonitorLoopTest, RollOverTheBoundIsAnErrorOfThatPlant) {
  Steps(50);
  Step(P{.phi = 20 * kDeg});
  const auto roll = Published("roll", "plant");
  ASSERT_EQ(roll.size(), 1u) << Dump();
  EXPECT_EQ(roll[0].level, Level::kError);
  EXPECT_EQ(roll[0].bicycle_id, 1u);
  EXPECT_NEAR(roll[0].value, 20 * kDeg, 1e-9);
  EXPECT_EQ(roll[0].time_ns, kStart + 50 * kPeriod + 2'000'000)
      << "the monitor time the state was taken, not the period's tick";
  EXPECT_EQ(out.worst, Level::kError);
  // Back under the bound, it clears after the hold.
  Steps(150);
  EXPECT_EQ(Levels("roll", "plant"), (std::vector<Level>{Level::kError, Level::kOk})) << Dump();
}

TEST_F(MonitorLoopTest, ASaturatedCommandWarnsAndMostlySaturatedIsAnError) {
  Steps(50);
  Step(P{.saturated = true});
  EXPECT_EQ(Levels("saturation", "controller"), std::vector<Level>{Level::kWarn}) << Dump();
  Steps(100, P{.saturated = true});
  EXPECT_EQ(Levels("saturation", "controller"),
            (std::vector<Level>{Level::kWarn, Level::kError}))
      << Dump();
  EXPECT_EQ(Loop().summary().saturated_commands, 101u);
}

// The plant's status goes to the rules in arrival order with the other streams: once it names
// the controller in charge, another writer's commands are not the bicycle's, and its count of
// foreign commands is an intrusion, published at the monitor time the status was taken.
TEST_F(MonitorLoopTest, ThePlantsStatusIsFedInArrivalOrder) {
  Steps(50);
  bus::PlantStatus st;
  st.bicycle_id = 1;
  st.source_id = 11;            // the plant Step publishes for bicycle 1
  st.commander_source_id = 99;  // not the scripted controller (21)
  st.foreign_commands = 5;
  st.foreign_writer = "010f78fd.00000202";
  const std::int64_t at = NextTick() - kPeriod + 1'000'000;  // before the period's state
  in.statuses.push_back({at, st});
  Steps(100, P{.saturated = true});
  EXPECT_EQ(out.statuses_seen, 1u);
  EXPECT_EQ(Loop().summary().statuses, 1u);
  EXPECT_EQ(Loop().summary().saturated_commands, 0u) << Dump();
  const auto intrusion = Published("intrusion", "010f78fd.00000202");
  ASSERT_FALSE(intrusion.empty()) << Dump();
  EXPECT_EQ(intrusion[0].level, Level::kError);
  EXPECT_EQ(intrusion[0].time_ns, at);
}

TEST_F(MonitorLoopTest, AGapInTheStatesIsADeadlineMissThenALivenessFault) {
  Steps(100);
  // The plant goes on publishing but nothing reaches the monitor for 20 periods.
  Steps(20, P{.state = false, .command = false});
  EXPECT_EQ(Levels("liveness", "plant"), (std::vector<Level>{Level::kWarn, Level::kStale}))
      << Dump();
  const auto stale = Published("liveness", "plant").back();
  EXPECT_LE(PeriodOf(stale) - 100, 11) << "stale within the configured 10 periods";
  EXPECT_EQ(Loop().summary().worst, Level::kStale);
  // When states come again, the sequence numbers the monitor never saw are a gap.
  Steps(5);
  const auto gap = Published("deadline", "state");
  ASSERT_EQ(gap.size(), 1u) << Dump();
  EXPECT_EQ(gap[0].level, Level::kError);
  EXPECT_EQ(gap[0].value, 20) << "states missing from the stream";
  // Liveness comes down once they have flowed for the hold (a second).
  Steps(110);
  EXPECT_EQ(Published("liveness", "plant").back().level, Level::kOk) << Dump();
}

TEST_F(MonitorLoopTest, MissingCommandsAreDeadlineMissesAndASilentControllerGoesStale) {
  Steps(100);
  // The plant goes on; its states say no answer came to the one before.
  Steps(20, P{.command = false, .latency_ns = -1});
  EXPECT_EQ(Levels("deadline", "command"), (std::vector<Level>{Level::kWarn, Level::kError}))
      << Dump();
  EXPECT_EQ(Levels("liveness", "controller"), (std::vector<Level>{Level::kWarn, Level::kStale}))
      << Dump();
  EXPECT_TRUE(Published("liveness", "plant").empty()) << Dump();
  EXPECT_EQ(Loop().summary().deadline_misses, 20u);
}

TEST_F(MonitorLoopTest, SilenceAfterTheRunEndedIsNoFault) {
  Steps(100);
  Step(P{.command = false, .run_ended = true});
  Silence(100);
  EXPECT_TRUE(Alarms().empty()) << Dump();
  EXPECT_EQ(Loop().summary().worst, Level::kOk);
}

TEST_F(MonitorLoopTest, TheStateReadersStatusIsPolledEveryPeriod) {
  in.state_status.matched_writers = 1;
  in.state_status.alive_writers = 1;
  Steps(20);
  EXPECT_TRUE(Alarms().empty()) << Dump();
  // The plant's writer is gone before its run said it ended.
  in.state_status = {};
  Steps(1, P{.state = false, .command = false});
  const auto bus = Published("liveness", "bus/riderless/state");
  ASSERT_EQ(bus.size(), 1u) << Dump();
  EXPECT_EQ(bus[0].level, Level::kWarn);
  EXPECT_EQ(bus[0].bicycle_id, 0u) << "the bus's own status is domain-wide";
  // The command reader's DDS deadline misses count towards its own deadline.
  in.command_status.matched_writers = 1;
  for (int i = 1; i <= 5; ++i) {
    in.command_status.requested_deadline_missed = static_cast<std::uint64_t>(i) * 20;
    Steps(1);
  }
  const auto dl = Published("deadline", "bus/riderless/command");
  ASSERT_EQ(dl.size(), 1u) << Dump();
  EXPECT_EQ(dl[0].level, Level::kWarn);
}

// A plant's last state ("run ended") and its writer's unmatching land between the period's
// take of states and its read of the reader's status. Read in that order, the monitor saw the
// writer gone before the run's end and warned of a plant that had ended in order (a CI run,
// Fast DDS plant, Cyclone DDS monitor); the status is read first now.
TEST_F(MonitorLoopTest, AWriterGoneWithItsLastStateOnItsWayIsNoLivenessFault) {
  in.state_status.matched_writers = 1;
  in.state_status.alive_writers = 1;
  Steps(20);
  bus::State last;
  last.bicycle_id = 1;
  last.source_id = 11;
  last.sequence_number = 21;
  last.sample_time_ns = 5'000'000'000 + 21 * kPeriod;
  last.speed = 1.7;
  last.command_latency_ns = 400'000;
  last.run_ended = true;
  in.last_state_after_take = last;
  Step();  // period 21, answered; the last state and the unmatching come after its take
  Silence(100);
  EXPECT_TRUE(Published("liveness", "bus/riderless/state").empty()) << Dump();
  EXPECT_TRUE(Alarms().empty()) << Dump();
}

TEST_F(MonitorLoopTest, SamplesAreFedInArrivalOrderAcrossTopics) {
  // The plant says in its status which controller's commands it applies; another
  // controller's command counts only when it was taken before the first status that said so.
  Steps(1, P{.state = false, .command = false});
  bus::State s;
  s.bicycle_id = 1;
  s.source_id = 11;
  bus::PlantStatus st;
  st.bicycle_id = 1;
  st.source_id = 11;
  st.commander_source_id = 21;
  bus::Command standby;
  standby.bicycle_id = 1;
  standby.source_id = 33;
  standby.saturated = true;
  standby.torque = 1.5;
  standby.torque_unsaturated = 3.0;
  standby.schedule_id = "paper-prototype";
  const std::int64_t t = NextTick() - kPeriod;
  in.commands.push_back({t + 1'000'000, standby});  // before the state: counted
  in.states.push_back({t + 2'000'000, s});
  in.statuses.push_back({t + 2'500'000, st});
  standby.state_sequence_number = 1;
  in.commands.push_back({t + 3'000'000, standby});  // after it: not the plant's, skipped
  Run();
  EXPECT_EQ(Loop().summary().saturated_commands, 1u) << Dump();
  EXPECT_EQ(Levels("saturation", "controller"), std::vector<Level>{Level::kWarn}) << Dump();
}

TEST_F(MonitorLoopTest, AnotherBicycleIsIgnoredWhenWatchingOne) {
  Steps(20);
  Steps(20, P{.phi = 20 * kDeg, .bicycle = 2});
  EXPECT_TRUE(Published("roll", "plant").empty()) << Dump();
  EXPECT_EQ(Loop().summary().ignored, 40u);
  EXPECT_EQ(Loop().summary().bicycles, 1u);
}

TEST_F(MonitorLoopFleetTest, EachBicycleOfAFleetGetsItsOwnHealth) {
  for (int i = 0; i < 50; ++i) {
    Step(P{.bicycle = 1});
    Step(P{.bicycle = 2});
    Step(P{.bicycle = 3});
  }
  Step(P{.phi = 20 * kDeg, .bicycle = 2});
  const auto roll = Published("roll", "plant");
  ASSERT_EQ(roll.size(), 1u) << Dump();
  EXPECT_EQ(roll[0].bicycle_id, 2u);
  EXPECT_EQ(Loop().summary().bicycles, 3u);
  EXPECT_EQ(Loop().engine().CurrentLevel(1, Rule::kRoll, "plant"), Level::kOk);
  EXPECT_EQ(Loop().engine().CurrentLevel(2, Rule::kRoll, "plant"), Level::kError);
}

TEST_F(MonitorLoopTest, HealthTheBusRefusedIsCountedAsDropped) {
  out.accept = false;
  Steps(50);
  Step(P{.phi = 20 * kDeg});
  EXPECT_GE(out.health.size(), 1u);
  EXPECT_EQ(Loop().health_dropped(), out.health.size());
}

TEST_F(MonitorLoopTest, TheRunEndsWithThePeriodThatReachesItsEnd) {
  end_ns = kStart + 5 * kPeriod;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(Run()) << "period " << i + 1;
  EXPECT_FALSE(Run()) << "the fifth period ticks at the end";
  EXPECT_EQ(out.periods, 5) << "and is reported in full";
}

}  // namespace
}  // namespace riderless::monitor
