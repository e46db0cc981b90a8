// riderless run --bicycles N's verdict (issue 28): each bicycle judged on its own share of the
// summary, as a run of one; the fleet as expected only when every bicycle is and the monitor
// saw them all.

#include "fleet_verdict.h"

#include <gtest/gtest.h>

namespace riderless::tools {
namespace {

nlohmann::json Bicycle(int id, bool fallen) {
  return {{"id", id},
          {"middleware", {{"plant", "cyclonedds"}, {"controller", "fastdds"}}},
          {"plant",
           {{"controlled", true}, {"fallen", fallen}, {"t_end", fallen ? 3.5 : 30.0},
            {"phi_max_abs_rad", 0.05}, {"latency_us", {{"p50", 250}, {"p99", 900}}},
            {"missing_commands", 0}}},
          {"controller", {{"commands", 3000}}},
          {"standby", nullptr},
          {"exit_codes", {{"plant", 0}, {"controller", 0}}}};
}

nlohmann::json Fleet(std::vector<nlohmann::json> bicycles, int seen) {
  return {{"scenario", "paper-controlled"},
          {"mode", "realtime"},
          {"domain", 7},
          {"monitor", {{"bicycles", seen}}},
          {"monitor_events", nlohmann::json::array()},
          {"exit_codes", {{"monitor", 0}}},
          {"interrupted", false},
          {"bicycles", std::move(bicycles)}};
}

TEST(FleetVerdict, EveryBicycleUpAndSeenIsAsExpected) {
  const auto fleet = Fleet({Bicycle(1, false), Bicycle(2, false)}, 2);
  const FleetVerdict v = JudgeFleet(fleet);
  EXPECT_EQ(v.exit_code, kRunAsExpected);
  ASSERT_EQ(v.bicycles.size(), 2u);
  EXPECT_TRUE(v.failures.empty());
  const std::string text = FormatFleetVerdict(fleet, v);
  EXPECT_NE(text.find("2 of 2 as expected"), std::string::npos) << text;
  EXPECT_NE(text.find("bicycle 2  cyclonedds:fastdds  upright"), std::string::npos) << text;
}

TEST(FleetVerdict, OneFallenBicycleFailsTheFleetAndIsNamed) {
  const auto fleet = Fleet({Bicycle(1, false), Bicycle(2, true)}, 2);
  const FleetVerdict v = JudgeFleet(fleet);
  EXPECT_EQ(v.exit_code, kRunFailed);
  EXPECT_EQ(v.bicycles[0].exit_code, kRunAsExpected);
  EXPECT_EQ(v.bicycles[1].exit_code, kRunFailed);
  ASSERT_FALSE(v.failures.empty());
  EXPECT_EQ(v.failures[0], "bicycle 2: the controlled bicycle fell at 3.50 s");
  EXPECT_NE(FormatFleetVerdict(fleet, v).find("FELL at 3.50 s"), std::string::npos);
}

TEST(FleetVerdict, AMonitorAlarmAboutOneBicycleCountsForThatOneOnly) {
  auto fleet = Fleet({Bicycle(1, false), Bicycle(2, false)}, 2);
  fleet["monitor_events"].push_back(
      {{"bicycle_id", 2}, {"rule", "roll"}, {"subject", "plant"}, {"level", "ERROR"}});
  const FleetVerdict v = JudgeFleet(fleet);
  EXPECT_EQ(v.bicycles[0].exit_code, kRunAsExpected);
  EXPECT_EQ(v.bicycles[1].exit_code, kRunFailed);
  EXPECT_EQ(v.exit_code, kRunFailed);
}

TEST(FleetVerdict, ABicycleTheMonitorNeverSawFailsTheFleet) {
  const FleetVerdict v = JudgeFleet(Fleet({Bicycle(1, false), Bicycle(2, false)}, 1));
  EXPECT_EQ(v.exit_code, kRunFailed);
  ASSERT_EQ(v.failures.size(), 1u);
  EXPECT_EQ(v.failures[0], "the monitor saw 1 of 2 bicycles");
}

TEST(FleetVerdict, InterruptedIsInterrupted) {
  auto fleet = Fleet({Bicycle(1, false)}, 1);
  fleet["interrupted"] = true;
  EXPECT_EQ(JudgeFleet(fleet).exit_code, kRunInterrupted);
}

}  // namespace
}  // namespace riderless::tools
