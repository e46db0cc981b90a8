#include "riderless/gains/schedule_check.h"

#include <cmath>

#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/lmi_synthesis.h"
#include "test_schedules.h"

#include <Eigen/Eigenvalues>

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

// The worst damping of A(v) + B·K(v) over v.
double MinDamping(const GainSchedule& s, double v) {
  const GainScheduleEvaluator e(s);
  const Eigen::EigenSolver<Matrix4> es(s.model.A(v) + s.model.B() * e.Evaluate(v).K, false);
  double z = 1.0;
  for (int i = 0; i < 4; ++i) z = std::min(z, -es.eigenvalues()(i).real() / std::abs(es.eigenvalues()(i)));
  return z;
}

TEST(ScheduleCheckTest, RefusesAScheduleThatPassesTheFineGridButFailsBetweenItsSamples) {
  // Through the file format, as `riderless-gains check` and the controller would see it.
  const GainSchedule s = ParseGainSchedule(SerializeGainSchedule(testing::BetweenSamplesTrap()), "trap");
  // The fine grid sees nothing wrong: every sample inside the region, (8) everywhere.
  CheckOptions sampled_only;
  sampled_only.prove = false;
  const CheckReport sampled = CheckSchedule(s, s.model, sampled_only);
  EXPECT_TRUE(sampled.passed) << FormatCheckReport(sampled, true);
  EXPECT_GE(sampled.worst_damping, 0.64);
  // Yet between its first two samples (2.000 and 2.005 m/s) the poles leave the sector.
  double worst = 1.0;
  for (int k = 0; k <= 120; ++k) worst = std::min(worst, MinDamping(s, 2.0 + 0.005 * std::pow(10.0, -k / 20.0)));
  EXPECT_LT(worst, 0.3);
  // The proof refuses it and names the segment and the condition.
  const CheckReport r = CheckSchedule(s, s.model);
  EXPECT_FALSE(r.passed);
  EXPECT_TRUE(r.failing.empty());  // the samples still pass
  ASSERT_EQ(r.proof.segments.size(), 1u);
  EXPECT_FALSE(r.proof.proved);
  EXPECT_EQ(r.proof.segments[0].failed, "sector (10)");
  // Its Y fails (10) on the segment: Y_A and Y_B are Lyapunov matrices of their closed loops
  // but not sector certificates (were both, every mixture of the two would be one too, and
  // the poles could not leave the sector). The fine check looks at poles, not at Y.
  EXPECT_GE(r.proof.segments[0].failed_lo, 2.0);
  EXPECT_LE(r.proof.segments[0].failed_hi, 2.05);
  EXPECT_GT(r.proof.segments[0].failed_estimate, 0.0);
  ASSERT_EQ(r.unproved.size(), 1u);
  EXPECT_EQ(r.unproved[0], SpeedRange(2.0, 2.05));
  EXPECT_EQ(r.failing_segments, std::vector<int>{0});
  EXPECT_TRUE(std::isnan(r.certified.first));
  const std::string text = FormatCheckReport(r);
  EXPECT_NE(text.find("NOT PROVED            segment 0 [2.000, 2.050] m/s: sector (10)"), std::string::npos)
      << text;
}

TEST(ScheduleCheckTest, CertifiesOnlyTheProvedSegments) {
  // A designed schedule with one segment's end replaced by the trap's: the segments either
  // side of it lose their proof, the certified range stops before them.
  GainSchedule s = Designed().schedule;
  const CheckReport good = CheckSchedule(s, s.model);
  ASSERT_TRUE(good.passed) << FormatCheckReport(good);
  EXPECT_TRUE(good.proof.proved);
  EXPECT_EQ(good.proof.segments.size(), s.speeds.size() - 1);
  s.Y.back() *= 1e-6;  // K unchanged, but Y falls a millionfold across the last segment
  s.Kbar.back() *= 1e-6;
  const CheckReport r = CheckSchedule(s, s.model);
  EXPECT_FALSE(r.passed);
  ASSERT_FALSE(r.unproved.empty());
  EXPECT_EQ(r.unproved.back().second, s.speeds.back());
  EXPECT_EQ(r.certified.first, s.speeds.front());
  EXPECT_LE(r.certified.second, r.unproved.front().first);
}

TEST(ScheduleCheckTest, RejectsACoarseCheck) {
  CheckOptions o;
  o.points_per_interval = 5;
  EXPECT_THROW(CheckSchedule(testing::SmallSchedule(), model::PaperPrototype(), o),
               std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
