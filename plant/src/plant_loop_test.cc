// PlantLoop on its own: a scripted plant and a scripted command source, so each period's
// read → command → write → advance, and what the summary and the record make of it, can be
// checked one by one. No simulator, no DDS.

#include "riderless/plant/plant_loop.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

constexpr double kDt = 0.01;
constexpr double kLimit = 1.5;       // N·m the fake actuator holds
constexpr double kPlausible = 10.0;  // above this a torque is rejected
const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// A plant that does what the interface promises and nothing more: a torque beyond the limit
/// is clamped, a non-finite or implausible one rejected (the last valid one holds), roll
/// moves by a fixed step per period, and it falls at a chosen period.
class ScriptedPlant final : public Plant {
 public:
  PlantState read() override {
    ++reads;
    PlantState measured = state;
    measured.phi += read_error;
    return measured;
  }
  CommandStatus write_at(double u, double delay_s) override {
    delays.push_back(delay_s);
    return write(u);
  }
  CommandStatus write(double u) override {
    writes.push_back(u);
    if (!std::isfinite(u) || std::abs(u) > kPlausible) return status_ = CommandStatus::kRejected;
    u_cmd_ = u;
    held_ = std::clamp(u, -kLimit, kLimit);
    return status_ = held_ == u ? CommandStatus::kApplied : CommandStatus::kSaturated;
  }
  void advance() override {
    if (state.fallen) return;
    writes_before_advance.push_back(writes.size());
    record_ = PeriodRecord{};
    record_.period = state.period;
    record_.t = state.t;
    record_.x[0] = state.phi;
    record_.v = state.v;
    record_.u_cmd = u_cmd_;
    record_.u_applied = held_;
    record_.saturated = status_ == CommandStatus::kSaturated;
    record_.status = status_;
    record_.gyro_bias = bias;
    record_.gyro_bias_estimate = bias_estimate;
    state.phi += roll_step;
    record_.phi_end = state.phi;
    ++state.period;
    state.t = static_cast<double>(state.period) * kDt;
    state.fallen = state.period == fall_at;
    status_ = CommandStatus::kApplied;
  }
  const PeriodRecord& last_period() const override { return record_; }
  double period() const override { return kDt; }
  std::string_view name() const override { return "scripted"; }

  PlantState state{.phi = 0.02, .v = 2.0};
  double roll_step = 0.001;
  double read_error = 0.0;  // read() reports the roll off by this (a sensor's error)
  double bias = kNaN, bias_estimate = kNaN;  // what the period record says of the gyro
  std::uint64_t fall_at = std::numeric_limits<std::uint64_t>::max();
  int reads = 0;
  std::vector<double> writes;
  std::vector<double> delays;  // of each write_at(), s
  std::vector<std::size_t> writes_before_advance;  // writes seen when each advance() came

 private:
  double u_cmd_ = 0.0, held_ = 0.0;
  CommandStatus status_ = CommandStatus::kApplied;
  PeriodRecord record_;
};

/// Hands out the scripted commands in turn (fresh zero once they run out) and remembers
/// the state each was asked for.
class ScriptedSource final : public CommandSource {
 public:
  CommandSample Command(const PlantState& s) override {
    asked.push_back(s);
    if (script.empty()) return {CommandSample::Status::kFresh, 0.0, 0.0};
    CommandSample c = script.front();
    script.pop_front();
    return c;
  }
  std::deque<CommandSample> script;
  std::vector<PlantState> asked;
};

CommandSample Fresh(double u, double latency_us = 250.0) {
  return {CommandSample::Status::kFresh, u, latency_us};
}
CommandSample Late(double u) { return {CommandSample::Status::kLate, u, 12'000.0}; }
CommandSample Missing() { return {CommandSample::Status::kMissing, 0.0, 0.0}; }

class PlantLoopTest : public ::testing::Test {
 protected:
  PlantLoop::TickResult Tick() { return loop.Tick(); }

  ScriptedPlant plant;
  ScriptedSource source;
  RunSummary summary{kDt};
  PlantLoop loop{plant, source, summary, nullptr, 1.0};
};

TEST_F(PlantLoopTest, AppliesTheCommandForTheCurrentStateBeforeAdvancing) {
  source.script = {Fresh(0.4)};
  const PlantLoop::TickResult r = Tick();
  EXPECT_TRUE(r.ran);
  EXPECT_FALSE(r.rejected_burst_started);
  EXPECT_EQ(r.command.status, CommandSample::Status::kFresh);
  EXPECT_EQ(r.command.torque, 0.4);
  ASSERT_EQ(source.asked.size(), 1u);
  EXPECT_EQ(source.asked[0].period, 0u);
  EXPECT_EQ(source.asked[0].phi, 0.02) << "the command is asked for the period's state";
  EXPECT_EQ(plant.writes, std::vector<double>{0.4});
  EXPECT_EQ(plant.writes_before_advance, std::vector<std::size_t>{1}) << "written, then advanced";
  EXPECT_EQ(summary.periods(), 1u);
  EXPECT_EQ(summary.late(), 0u);
  EXPECT_EQ(summary.missing(), 0u);
  EXPECT_EQ(summary.latency().count(), 1u);
  EXPECT_EQ(summary.u_max_abs(), 0.4);
}

TEST_F(PlantLoopTest, EachPeriodAsksForItsOwnStateInOrder) {
  for (int i = 0; i < 5; ++i) Tick();
  ASSERT_EQ(source.asked.size(), 5u);
  for (std::size_t i = 0; i < source.asked.size(); ++i) {
    EXPECT_EQ(source.asked[i].period, i);
    EXPECT_DOUBLE_EQ(source.asked[i].t, static_cast<double>(i) * kDt);
  }
  EXPECT_EQ(summary.periods(), 5u);
}

TEST_F(PlantLoopTest, ALateCommandIsAppliedAndCountedLate) {
  source.script = {Late(0.3)};
  EXPECT_EQ(Tick().command.status, CommandSample::Status::kLate);
  EXPECT_EQ(plant.writes, std::vector<double>{0.3}) << "late is better than nothing";
  EXPECT_EQ(summary.late(), 1u);
  EXPECT_EQ(summary.missing(), 0u);
  EXPECT_EQ(summary.latency().count(), 1u);
  EXPECT_EQ(plant.last_period().u_applied, 0.3);
}

TEST_F(PlantLoopTest, AMissingCommandWritesNothingSoThePreviousTorqueHolds) {
  source.script = {Fresh(0.5), Missing()};
  Tick();
  Tick();
  EXPECT_EQ(plant.writes, std::vector<double>{0.5}) << "nothing written for the missing one";
  EXPECT_EQ(plant.last_period().u_applied, 0.5);
  EXPECT_EQ(summary.missing(), 1u);
  EXPECT_EQ(summary.late(), 0u);
  EXPECT_EQ(summary.latency().count(), 1u) << "no latency for a command that never came";
  EXPECT_EQ(summary.periods(), 2u);
}

TEST_F(PlantLoopTest, ARejectedCommandIsCountedAndItsBurstReportedOnce) {
  source.script = {Fresh(0.2), Fresh(kNaN), Fresh(50.0), Fresh(0.1),
                   Fresh(std::numeric_limits<double>::infinity())};
  std::vector<bool> burst;
  for (int i = 0; i < 5; ++i) burst.push_back(Tick().rejected_burst_started);
  EXPECT_EQ(burst, (std::vector<bool>{false, true, false, false, true}))
      << "the first of each run of rejected commands after a valid one";
  EXPECT_EQ(summary.rejected(), 3u);
  EXPECT_EQ(plant.writes.size(), 5u) << "the plant judges; the loop passes every command on";
  // The rejected ones held the last valid torque.
  EXPECT_EQ(summary.u_max_abs(), 0.2);
}

TEST_F(PlantLoopTest, ASaturatedCommandIsAppliedAtTheLimitAndCounted) {
  source.script = {Fresh(3.0)};
  Tick();
  EXPECT_EQ(plant.last_period().u_applied, kLimit);
  EXPECT_EQ(summary.rejected(), 0u);
  EXPECT_DOUBLE_EQ(summary.saturated_s(), kDt);
  EXPECT_EQ(summary.ToJson()["u_cmd_max_abs_Nm"], 3.0) << "as commanded";
}

TEST_F(PlantLoopTest, AFreshCommandsLatencyReachesThePlantAsItsArrival) {
  // Fresh: from latency_us after the period's start (4.2 ms, and 12 ms: after the period's
  // end, which the plant takes from the next start). Late: over the whole period, as the
  // newest torque there is. Missing: nothing written. Unknown (NaN) or zero latency: none.
  source.script = {Fresh(0.1, 4200.0), Fresh(0.2, 12'000.0), Late(0.3), Missing(),
                   Fresh(0.4, kNaN), Fresh(0.5, 0.0)};
  for (int i = 0; i < 6; ++i) Tick();
  EXPECT_EQ(plant.delays, (std::vector<double>{4200.0 * 1e-6, 12'000.0 * 1e-6, 0.0, 0.0, 0.0}));
  EXPECT_EQ(plant.writes, (std::vector<double>{0.1, 0.2, 0.3, 0.4, 0.5}));
}

TEST(PlantLoop, LockstepIgnoresTheLatency) {
  ScriptedPlant plant;
  ScriptedSource source;
  source.script = {Fresh(0.1, 4200.0), Fresh(0.2, 800.0)};
  RunSummary summary(kDt);
  PlantLoop loop(plant, source, summary, nullptr, 1.0, PlantLoop::Latency::kIgnored);
  loop.Tick();
  loop.Tick();
  EXPECT_EQ(plant.delays, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(summary.latency().count(), 2u) << "measured and recorded all the same";
}

TEST(PlantLoop, TheRunEndsAtItsDurationRoundedToPeriods) {
  ScriptedPlant plant;
  ScriptedSource source;
  RunSummary summary(kDt);
  PlantLoop loop(plant, source, summary, nullptr, 0.0449);  // 4.49 periods: 4
  EXPECT_EQ(loop.RunToEnd(), 4u);
  EXPECT_TRUE(loop.done());
  const PlantLoop::TickResult after = loop.Tick();
  EXPECT_FALSE(after.ran);
  EXPECT_EQ(source.asked.size(), 4u) << "no command asked for once the run is over";
  EXPECT_EQ(plant.writes_before_advance.size(), 4u) << "nor the plant advanced";
  loop.Finish();
  EXPECT_FALSE(summary.fallen());
  EXPECT_DOUBLE_EQ(summary.t_end(), 4 * kDt);
  EXPECT_DOUBLE_EQ(summary.phi_final(), 0.02 + 4 * 0.001) << "the roll the last period ended at";
  EXPECT_EQ(summary.periods(), 4u);
}

TEST(PlantLoop, TheRunEndsWhenThePlantFalls) {
  ScriptedPlant plant;
  plant.fall_at = 3;
  plant.roll_step = 0.2;
  ScriptedSource source;
  RunSummary summary(kDt);
  PlantLoop loop(plant, source, summary, nullptr, 10.0);
  EXPECT_EQ(loop.RunToEnd(), 3u);
  loop.Finish();
  EXPECT_TRUE(summary.fallen());
  EXPECT_DOUBLE_EQ(summary.t_end(), 3 * kDt);
  EXPECT_DOUBLE_EQ(summary.phi_final(), 0.02 + 3 * 0.2);
  EXPECT_DOUBLE_EQ(summary.phi_max_abs(), 0.62);
}

TEST(PlantLoop, FinishedBeforeAnyPeriodTheSummaryHasTheStartingState) {
  ScriptedPlant plant;
  ScriptedSource source;
  RunSummary summary(kDt);
  PlantLoop loop(plant, source, summary, nullptr, 1.0);
  loop.Finish();
  EXPECT_EQ(summary.periods(), 0u);
  EXPECT_EQ(summary.phi_final(), 0.02);
  EXPECT_EQ(summary.t_end(), 0.0);
}

TEST(PlantLoop, ADurationThatIsNoPositiveNumberIsRefused) {
  ScriptedPlant plant;
  ScriptedSource source;
  RunSummary summary(kDt);
  for (double d : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(PlantLoop(plant, source, summary, nullptr, d), std::invalid_argument) << d;
  }
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("riderless-" + std::to_string(::getpid()) + "-" + name))
      .string();
}

TEST(PlantLoop, RecordsEachPeriodWithTheCommandsTimingAndNoLegsForAMissingOne) {
  const std::string path = TempPath("plant-loop.csv");
  ScriptedPlant plant;
  ScriptedSource source;
  CommandSample fresh = Fresh(0.4, 300.0);
  fresh.legs = {20.0, 90.0, 60.0, 150.0};
  fresh.period_start_ns = 7'000'000'000;
  CommandSample missing = Missing();
  missing.legs.state_out_us = 25.0;  // the state went out even though no answer came
  missing.period_start_ns = 7'010'000'000;
  source.script = {fresh, missing, Late(0.2)};
  RunSummary summary(kDt);
  {
    Recorder recorder(path, RecordColumns::kWithLegs);
    PlantLoop loop(plant, source, summary, &recorder, 0.03);
    loop.RunToEnd();
    recorder.Stop();
    loop.Finish();
  }
  const Record rec = ReadRecordFile(path);
  std::filesystem::remove(path);
  ASSERT_EQ(rec.rows.size(), 3u);
  const RecordRow& a = rec.rows[0];
  EXPECT_EQ(a.t, 0.0);
  EXPECT_EQ(a.phi, 0.02);
  EXPECT_EQ(a.u_cmd, 0.4);
  EXPECT_EQ(a.u_applied, 0.4);
  EXPECT_EQ(a.latency_us, 300.0);
  EXPECT_EQ(a.state_out_us, 20.0);
  EXPECT_EQ(a.to_controller_us, 90.0);
  EXPECT_EQ(a.compute_us, 60.0);
  EXPECT_EQ(a.to_plant_us, 150.0);
  EXPECT_EQ(a.period_start_ns, 7'000'000'000);
  EXPECT_EQ(a.command, CommandSample::Status::kFresh);
  const RecordRow& b = rec.rows[1];
  EXPECT_DOUBLE_EQ(b.t, kDt);
  EXPECT_TRUE(std::isnan(b.u_cmd)) << "no command this period";
  EXPECT_EQ(b.u_applied, 0.4) << "the previous torque held";
  EXPECT_TRUE(std::isnan(b.latency_us));
  EXPECT_EQ(b.state_out_us, 25.0);
  EXPECT_TRUE(std::isnan(b.to_controller_us));
  EXPECT_TRUE(std::isnan(b.compute_us));
  EXPECT_TRUE(std::isnan(b.to_plant_us));
  EXPECT_EQ(b.period_start_ns, 7'010'000'000);
  EXPECT_EQ(b.command, CommandSample::Status::kMissing);
  EXPECT_EQ(rec.rows[2].command, CommandSample::Status::kLate);
  EXPECT_EQ(summary.ToJson()["dropped_rows"], 0);
}

// The estimate columns: what read() gave the command source for the period (not the true
// state the row starts with) and the period record's gyro bias, true and estimated.
TEST(PlantLoop, RecordsTheStateTheControllerWasGivenBesideTheTrueOne) {
  const std::string path = TempPath("plant-loop-estimate.csv");
  ScriptedPlant plant;
  plant.read_error = 0.005;
  plant.bias = 1e-3;
  plant.bias_estimate = 0.9e-3;
  ScriptedSource source;
  RunSummary summary(kDt);
  {
    Recorder recorder(path, RecordLayout{RecordColumns::kStandard, true});
    PlantLoop loop(plant, source, summary, &recorder, 0.03);
    loop.RunToEnd();
    recorder.Stop();
  }
  const Record rec = ReadRecordFile(path);
  std::filesystem::remove(path);
  ASSERT_TRUE(rec.estimate);
  ASSERT_EQ(rec.rows.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const RecordRow& r = rec.rows[i];
    EXPECT_DOUBLE_EQ(r.phi, 0.02 + 0.001 * static_cast<double>(i)) << "the true roll";
    EXPECT_DOUBLE_EQ(r.phi_hat, source.asked[i].phi) << "what the controller was asked for";
    EXPECT_DOUBLE_EQ(r.phi_hat - r.phi, 0.005);
    EXPECT_DOUBLE_EQ(r.v_hat, 2.0);
    EXPECT_DOUBLE_EQ(r.gyro_bias, 1e-3);
    EXPECT_DOUBLE_EQ(r.gyro_bias_hat, 0.9e-3);
  }
}

}  // namespace
}  // namespace riderless::plant
