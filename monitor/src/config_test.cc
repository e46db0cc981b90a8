#include "riderless/monitor/config.h"

#include <cstdio>
#include <fstream>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

namespace riderless::monitor {
namespace {

std::string ErrorOf(const std::string& text) {
  MonitorConfig c;
  try {
    ApplyConfigJson(text, "test.json", c);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(MonitorConfig, DefaultsAreValidAndRoundTrip) {
  MonitorConfig d;
  EXPECT_NO_THROW(Validate(d, "defaults"));
  MonitorConfig c;
  c.roll.warn_rad = 0;  // overwritten by the round trip
  ApplyConfigJson(ToJson(d), "round-trip", c);
  EXPECT_NEAR(c.roll.warn_rad, d.roll.warn_rad, 1e-12);
  EXPECT_EQ(c.liveness.stale_periods, d.liveness.stale_periods);
  EXPECT_EQ(c.deadline.compute_warn_ns, d.deadline.compute_warn_ns);
  EXPECT_EQ(c.saturation.window_ns, d.saturation.window_ns);
}

TEST(MonitorConfig, OverridesOnlyTheKeysGiven) {
  MonitorConfig c;
  ApplyConfigJson(R"({"roll": {"warn_deg": 3}, "liveness": {"expect_controller": false}})", "t", c);
  EXPECT_NEAR(c.roll.warn_rad, 3 * std::numbers::pi / 180, 1e-12);
  EXPECT_FALSE(c.liveness.expect_controller);
  EXPECT_EQ(c.liveness.stale_periods, MonitorConfig{}.liveness.stale_periods);
}

TEST(MonitorConfig, ErrorsSayWhereWhatAndWhatWasExpected) {
  std::string e = ErrorOf(R"({"roll": {"warn_deg": "five"}})");
  EXPECT_NE(e.find("test.json"), std::string::npos) << e;
  EXPECT_NE(e.find("roll.warn_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number"), std::string::npos) << e;

  e = ErrorOf(R"({"roll": {"warn_degrees": 5}})");
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("warn_deg"), std::string::npos) << e;

  e = ErrorOf(R"({"roll": {"warn_deg": 20}})");
  EXPECT_NE(e.find("warn_deg < error_deg"), std::string::npos) << e;

  e = ErrorOf(R"({"liveness": {"stale_periods": 0}})");
  EXPECT_NE(e.find("liveness.stale_periods"), std::string::npos) << e;

  e = ErrorOf("{not json");
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;

  e = ErrorOf(R"({"format": "riderless.gain-schedule/1"})");
  EXPECT_NE(e.find("riderless.monitor-config/1"), std::string::npos) << e;
}

TEST(MonitorConfig, LoadConfigNamesAnUnreadableFile) {
  try {
    LoadConfig("/nonexistent/monitor.json");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/monitor.json"), std::string::npos);
  }
}

TEST(MonitorConfig, ShippedExampleLoads) {
  const auto c = LoadConfig(std::string(RIDERLESS_MONITOR_DIR) + "/monitor-config.example.json");
  EXPECT_GT(c.roll.fallen_rad, c.roll.error_rad);
}

}  // namespace
}  // namespace riderless::monitor
