#include "riderless/plant/run_summary.h"

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

TEST(RunSummaryTest, JsonHasTheAgreedKeys) {
  RunSummary s(0.01);
  s.AddPeriod(0.01, 2.0, 1.5, true);
  s.AddPeriod(-0.03, 0.5, 0.5, false);
  s.AddLate();
  s.AddMissing();
  s.AddLatency(120.0);
  s.Finish(0.02, -0.02, false);
  const nlohmann::json j = s.ToJson();
  for (const char* key : {"fallen", "t_end", "phi_final_rad", "phi_max_abs_rad", "u_max_abs_Nm",
                          "saturated_s", "late_commands", "missing_commands", "latency_us"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["fallen"], false);
  EXPECT_DOUBLE_EQ(j["phi_max_abs_rad"].get<double>(), 0.03);
  EXPECT_DOUBLE_EQ(j["u_max_abs_Nm"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["u_cmd_max_abs_Nm"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["saturated_s"].get<double>(), 0.01);
  EXPECT_EQ(j["late_commands"], 1);
  EXPECT_EQ(j["missing_commands"], 1);
  EXPECT_EQ(j["latency_us"]["p50"], 120.0);
  EXPECT_EQ(j["latency_us"]["p99"], 120.0);
  EXPECT_EQ(j["latency_us"]["max"], 120.0);
}

}  // namespace
}  // namespace riderless::plant
