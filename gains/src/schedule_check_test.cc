#include "riderless/gains/schedule_check.h"

#include <cmath>

#include <gtest/gtest.h>

#include "riderless/gains/lmi_synthesis.h"
#include "test_schedules.h"

namespace riderless::gains {
namespace {

// A designed schedule on a small range, shared by the tests below (one solve).
const SynthesisResult& Designed() {
  static const SynthesisResult r = [] {
    SynthesisOptions o;
    o.v_min = 1.5;
    o.v_max = 2.5;
    o.grid_intervals = 10;
    return Synthesize(model::PaperPrototype(), o);
  }();
  return r;
}

TEST(ScheduleCheckTest, DesignedSchedulePasses) {
  const GainSchedule& s = Designed().schedule;
  const CheckReport r = CheckSchedule(s, s.model);
  EXPECT_TRUE(r.passed) << FormatCheckReport(r, true);
  EXPECT_TRUE(r.failing.empty());
  EXPECT_EQ(r.certified.first, s.speeds.front());
  EXPECT_EQ(r.certified.second, s.speeds.back());
  // At least ten times finer than the design grid.
  EXPECT_GE(r.samples.size(), 10 * (s.speeds.size() - 1) + 1);
  EXPECT_GE(r.worst_damping, 0.6 - 1e-6);
  EXPECT_LT(r.max_rate_eig, 0.0);
  EXPECT_GT(r.initial_torque, 0.0);
  EXPECT_GE(r.simulated_peak_torque, r.initial_torque - 1e-12);
  EXPECT_GE(r.lyapunov_torque_bound, r.simulated_peak_torque * (1 - 1e-9));
  // |K x0| for x0 = [φ0, 0, 0, 0] is |k_φ φ0| at the worst speed.
  double kphi = 0.0;
  for (const auto& sample : r.samples) kphi = std::max(kphi, std::abs(sample.K(0)));
  EXPECT_NEAR(r.initial_torque, kphi * 2.25 * M_PI / 180.0, 1e-9);
  EXPECT_NE(FormatCheckReport(r).find("worst damping ratio"), std::string::npos);
}

TEST(ScheduleCheckTest, ZeroGainsFailAndTheSpeedsAreNamed) {
  GainSchedule s = Designed().schedule;
  for (auto& k : s.Kbar) k.setZero();
  for (auto& k : s.K) k.setZero();
  const CheckReport r = CheckSchedule(s, s.model);
  EXPECT_FALSE(r.passed);
  ASSERT_FALSE(r.failing.empty());
  EXPECT_EQ(r.failing.front().first, 1.5);   // the open loop is unstable below 3.4 m/s
  EXPECT_EQ(r.failing.back().second, 2.5);
  EXPECT_GT(r.max_real_part, 0.0);
  EXPECT_TRUE(std::isnan(r.certified.first));
  EXPECT_NE(FormatCheckReport(r).find("[1.500, 2.500] m/s"), std::string::npos)
      << FormatCheckReport(r);
}

TEST(ScheduleCheckTest, ReportsWhereSteeringLosesControl) {
  // Near v ≈ 0.034 m/s the paper prototype's steering torque cannot reach its unstable
  // mode (the PBH measure goes to 0): the check must say so whatever the gains.
  GainSchedule s = testing::SmallSchedule();
  s.speeds = {0.0, 0.5, 1.0};
  s.certified_range = {0.0, 1.0};  // fine grid step 0.05 m/s: the minimum is located by search
  const CheckReport r = CheckSchedule(s, s.model);
  ASSERT_FALSE(r.weak_control.empty());
  EXPECT_LE(r.weak_control.front().first, 0.034);
  EXPECT_GE(r.weak_control.front().second, 0.034);
  EXPECT_LT(r.min_unstable_pbh, 1e-3);
  EXPECT_NEAR(r.min_unstable_pbh_v, 0.034, 0.001);
  EXPECT_LT(r.min_unstable_pbh, 1e-5);
}

TEST(ScheduleCheckTest, RejectsACoarseCheck) {
  CheckOptions o;
  o.points_per_interval = 5;
  EXPECT_THROW(CheckSchedule(testing::SmallSchedule(), model::PaperPrototype(), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
