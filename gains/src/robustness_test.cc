#include "riderless/gains/robustness.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/robustness_plot.h"
#include "riderless/model/discretize.h"

namespace riderless::gains {
namespace {

GainSchedule Shipped() {
  return ParseGainScheduleFile(std::string(RIDERLESS_GAINS_SCHEDULES) + "/paper-prototype.json");
}

// The schedule issue 29's independent figures were computed on: the shipped one before the
// proof between grid points (issue 30) regenerated it (its gains moved by up to 1 %, and the
// tolerated speed error at 0.5 m/s by 0.008).
GainSchedule Issue29s() {
  return ParseGainScheduleFile(std::string(RIDERLESS_GAINS_TESTDATA) +
                               "/paper-prototype-issue29.json");
}

double Radius(const GainSchedule& s, double v, double v_hat) {
  const GainScheduleEvaluator e(s);
  const auto d = model::DiscretizeZoh(s.model, v, 0.01);
  const Matrix4 a = d.Ad + d.Bd * e.Evaluate(v_hat).K;
  return Eigen::EigenSolver<Matrix4>(a, false).eigenvalues().cwiseAbs().maxCoeff();
}

// Issue 29's independent computation of the tolerated speed error (continuous loop, frozen
// speed, K at r·v), on the schedule it used: r ≤ 1.165 at 0.5 m/s, 1.12 at 1, 1.085 at 2.1,
// 1.08 at 3, 1.065 at 4.
TEST(RobustnessTest, Issue29sSpeedErrorFigures) {
  const GainSchedule s = Issue29s();
  const RobustnessReport r = ComputeRobustness(s, s.model);
  const std::pair<double, double> issue[] = {{0.5, 1.165}, {1.0, 1.12}, {2.1, 1.085}, {3.0, 1.08}, {4.0, 1.065}};
  for (const auto& [v, r_max] : issue) {
    const SpeedRobustness* x = nullptr;
    for (const auto& sp : r.speeds) {
      if (std::abs(sp.v - v) < 1e-9) x = &sp;
    }
    ASSERT_NE(x, nullptr) << v;
    EXPECT_NEAR(x->speed_scale_continuous.hi, r_max, 0.006) << v;
  }
}

// The shipped schedule's figures, printed, and held against what they must satisfy.
TEST(RobustnessTest, TheShippedSchedulesFiguresHoldWhatTheyClaim) {
  const GainSchedule s = Shipped();
  const RobustnessReport r = ComputeRobustness(s, s.model);
  std::printf("%s", FormatRobustness(r).c_str());
  ASSERT_FALSE(r.speeds.empty());
  for (const auto& sp : r.speeds) {
    ASSERT_TRUE(sp.stable) << sp.v;
    EXPECT_LT(sp.speed_scale.lo, 1.0) << sp.v;
    EXPECT_GT(sp.speed_scale.hi, 1.0) << sp.v;
    EXPECT_GT(sp.tolerated_speed_error, 0.0) << sp.v;
    // The interval's upper end is where the sampled loop loses stability.
    if (std::isfinite(sp.speed_scale.hi)) {
      EXPECT_LT(Radius(s, sp.v, (sp.speed_scale.hi - 1e-3) * sp.v), 1.0) << sp.v;
      EXPECT_GT(Radius(s, sp.v, (sp.speed_scale.hi + 2e-3) * sp.v), 1.0) << sp.v;
    }
    // The disk margin guarantees gain and phase together: its gain interval lies inside the
    // gain margin's (which tolerates a gain change alone).
    EXPECT_GE(sp.disk_gain.lo, sp.gain.lo - 1e-3) << sp.v;
    EXPECT_LE(sp.disk_gain.hi, sp.gain.hi * (1 + 1e-3)) << sp.v;
    EXPECT_GT(sp.disk_alpha, 0.0) << sp.v;
    // The ellipsoid's bound is sound: never above what the loop actually recovers from.
    EXPECT_GT(sp.roll_bound_deg, 0.0) << sp.v;
    EXPECT_LE(sp.roll_bound_deg, sp.roll_simulated_deg + 0.01) << sp.v;
  }
  const auto j = RobustnessToJson(r);
  EXPECT_EQ(j["speeds"].size(), r.speeds.size());
  EXPECT_TRUE(j["speeds"][0]["speed_error"].contains("tolerated"));
  EXPECT_TRUE(j["speeds"][0]["recoverable_roll_deg"].contains("bound"));
}

// The simulated recoverable roll against issue 29's (the discrete loop with the 1.5 N·m
// clamp at frozen speeds): about 1.7° at 0.5 m/s, 4.6° at 1, 10.1° at 1.6.
TEST(RobustnessTest, SimulatedRecoverableRollAsIssue29Found) {
  const GainSchedule s = Issue29s();
  RobustnessOptions o;
  o.thetas = {1.0};
  for (const auto& [v, roll] : {std::pair{0.5, 1.7}, std::pair{1.0, 4.6}, std::pair{1.6, 10.1}}) {
    const SpeedRobustness x = RobustnessAt(s, s.model, v, o);
    EXPECT_NEAR(x.roll_simulated_deg, roll, 0.1 * roll) << v;
  }
}

TEST(RobustnessTest, OptionsOutOfRangeAreRefused) {
  const GainSchedule s = Shipped();
  RobustnessOptions o;
  o.period_s = 0;
  EXPECT_THROW(ComputeRobustness(s, s.model, o), std::invalid_argument);
  o = {};
  o.thetas = {1.5};
  EXPECT_THROW(ComputeRobustness(s, s.model, o), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains

namespace riderless::gains {
namespace {

// The schedule designed with riderless-synth --speed-error 0.1 (gains/schedules/
// paper-prototype-robust.json): its sampled loop stays stable for a speed read anywhere in
// [0.9, 1.1]·v at every reported speed, which the shipped one does not above 1 m/s.
TEST(RobustnessTest, TheRobustScheduleToleratesTenPercent) {
  const GainSchedule robust =
      ParseGainScheduleFile(std::string(RIDERLESS_GAINS_SCHEDULES) + "/paper-prototype-robust.json");
  EXPECT_DOUBLE_EQ(robust.design.speed_error, 0.1);
  const RobustnessReport r = ComputeRobustness(robust, robust.model);
  std::printf("%s", FormatRobustness(r).c_str());
  ASSERT_EQ(r.speeds.size(), 8u);
  for (const auto& sp : r.speeds) {
    EXPECT_LE(sp.speed_scale.lo, 0.9) << sp.v;
    EXPECT_GE(sp.speed_scale.hi, 1.1) << sp.v;
    EXPECT_GE(sp.speed_scale_continuous.hi, 1.1) << sp.v;
  }
  const GainSchedule shipped = Shipped();
  EXPECT_DOUBLE_EQ(shipped.design.speed_error, 0.0);  // a file from before the key: none
  EXPECT_LT(RobustnessAt(shipped, shipped.model, 3.0, {}).speed_scale.hi, 1.1);
}

// The report's figure: a block per schedule, a row per speed, the three panels.
TEST(RobustnessTest, ThePlotDrawsEverySpeedOfEverySchedule) {
  const GainSchedule s = Shipped();
  RobustnessOptions o;
  o.thetas = {1.0};
  const RobustnessReport r = ComputeRobustness(s, s.model, o);
  const std::string g = RobustnessPlotScript({{"least gain", r}, {"again", r}}, "x.svg");
  EXPECT_NE(g.find("name0 = 'least gain'"), std::string::npos);
  EXPECT_NE(g.find("$s1 << EOD"), std::string::npos);
  EXPECT_NE(g.find("layout 1,3"), std::string::npos);
  const std::size_t begin = g.find("$s0 << EOD\n") + 11;
  const std::string block = g.substr(begin, g.find("EOD\n", begin) - begin);
  const auto rows = static_cast<std::size_t>(std::count(block.begin(), block.end(), '\n'));
  EXPECT_EQ(rows, r.speeds.size());
  EXPECT_THROW(RobustnessPlotScript({{"x", r}}, "x.pdf"), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
