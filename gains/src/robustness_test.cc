#include "riderless/gains/robustness.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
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
  EXPECT_NE(g.find("layout 2,3"), std::string::npos);
  EXPECT_NE(g.find("using 1:8"), std::string::npos);  // the fifth panel, the offset held
  const std::size_t begin = g.find("$s0 << EOD\n") + 11;
  const std::string block = g.substr(begin, g.find("EOD\n", begin) - begin);
  const auto rows = static_cast<std::size_t>(std::count(block.begin(), block.end(), '\n'));
  EXPECT_EQ(rows, r.speeds.size());
  EXPECT_THROW(RobustnessPlotScript({{"x", r}}, "x.pdf"), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains

namespace riderless::gains {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

const SpeedRobustness& At(const RobustnessReport& r, double v) {
  for (const auto& sp : r.speeds) {
    if (std::abs(sp.v - v) < 1e-9) return sp;
  }
  throw std::runtime_error("no figures at " + std::to_string(v));
}

FactorRange Term(const SpeedRobustness& s, model::ModelTerm t) { return s.model_terms[static_cast<int>(t)]; }

// Issue 29's model errors, computed here: at 2.1 m/s the shipped schedule's loop goes unstable
// with the gravity term 27 % high or the v² stiffness term 15 % low (the issue's figures were
// for the continuous loop; these are for the sampled one, within 0.03 of them).
TEST(RobustnessTest, TheShippedScheduleToleratesTheIssuesModelErrorsOnly) {
  const GainSchedule s = Shipped();
  const RobustnessReport r = ComputeRobustness(s, s.model);
  const SpeedRobustness& v21 = At(r, 2.1);
  EXPECT_NEAR(Term(v21, model::ModelTerm::kGravity).hi, 1.27, 0.03);
  EXPECT_NEAR(Term(v21, model::ModelTerm::kStiffness).lo, 0.85, 0.03);
  // The input term is the gain margin seen from the plant: the same interval.
  for (const auto& sp : r.speeds) {
    EXPECT_NEAR(Term(sp, model::ModelTerm::kInput).lo, sp.gain.lo, 0.02) << sp.v;
  }
  // Each interval holds what it says: stable just inside, unstable just outside.
  auto radius = [&](double gravity) {
    const model::LpvModel m = model::ScaleModelTerms(s.model, {gravity, 1.0, 1.0, 1.0});
    const auto d = model::DiscretizeZoh(m, 2.1, 0.01);
    return Eigen::EigenSolver<Matrix4>(d.Ad + d.Bd * GainScheduleEvaluator(s).Evaluate(2.1).K, false)
        .eigenvalues().cwiseAbs().maxCoeff();
  };
  const double hi = Term(v21, model::ModelTerm::kGravity).hi;
  EXPECT_LT(radius(hi - 0.005), 1.0);
  EXPECT_GT(radius(hi + 0.005), 1.0);
}

// The box design (riderless-synth --model-box gravity=0.27,stiffness=0.15, shipped as
// paper-prototype-box.json) is stable at every corner of its box at every reported speed,
// which the shipped nominal schedule is not.
TEST(RobustnessTest, TheBoxScheduleHoldsAtEveryCornerOfItsBox) {
  const GainSchedule box =
      ParseGainScheduleFile(std::string(RIDERLESS_GAINS_SCHEDULES) + "/paper-prototype-box.json");
  EXPECT_EQ(model::FormatModelBox(box.design.model_box), "gravity=0.27,stiffness=0.15");
  const RobustnessReport r = ComputeRobustness(box, box.model);
  std::printf("%s", FormatRobustness(r).c_str());
  for (const auto& sp : r.speeds) {
    EXPECT_GE(Term(sp, model::ModelTerm::kGravity).hi, 1.27) << sp.v;
    EXPECT_LE(Term(sp, model::ModelTerm::kStiffness).lo, 0.85) << sp.v;
  }
  auto worst = [](const GainSchedule& s) {
    double w = 0;
    const GainScheduleEvaluator e(s);
    for (const model::LpvModel& m : model::ModelBoxVertices(s.model, model::ParseModelBox("gravity=0.27,stiffness=0.15"))) {
      for (double v = 0.2; v <= 5.0 + 1e-9; v += 0.1) {
        const auto d = model::DiscretizeZoh(m, v, 0.01);
        w = std::max(w, Eigen::EigenSolver<Matrix4>(d.Ad + d.Bd * e.Evaluate(v).K, false)
                            .eigenvalues().cwiseAbs().maxCoeff());
      }
    }
    return w;
  };
  EXPECT_LT(worst(box), 1.0);
  EXPECT_GT(worst(Shipped()), 1.0);
}

// Below the certified range the controller keeps the edge's gains (the evaluator clamps);
// issue 29 found K(0.2) unstable under about 0.14 m/s. The report says where, and it is so.
TEST(RobustnessTest, TheLoopBelowTheRangeIsStableDownToWhereTheReportSays) {
  const GainSchedule s = Shipped();
  const RobustnessReport r = ComputeRobustness(s, s.model);
  EXPECT_DOUBLE_EQ(r.below.edge, 0.2);
  EXPECT_NEAR(r.below.stable_to, 0.14, 0.01);
  EXPECT_LT(Radius(s, r.below.stable_to + 0.002, 0.2), 1.0);
  EXPECT_GT(Radius(s, r.below.stable_to - 0.002, 0.2), 1.0);
  EXPECT_DOUBLE_EQ(r.above.edge, 5.0);
  EXPECT_GT(r.above.stable_to, 5.0);
  const auto j = RobustnessToJson(r);
  EXPECT_DOUBLE_EQ(j["outside_range"]["below"]["stable_down_to"].get<double>(), r.below.stable_to);
  EXPECT_TRUE(j["speeds"][0]["model_terms"].contains("stiffness"));
  EXPECT_NE(FormatRobustness(r).find("below 0.200 m/s the gains stay K(0.200): stable down to"), std::string::npos);
  // What the sensor chain meets at the bottom of the range: the actuator holds only a small
  // roll offset there (0.13° at 0.2 m/s; the estimator's error is about 0.1°), a large one at
  // speed; the figure is what it says: the steady state's torque per degree times it is the limit.
  EXPECT_LT(At(r, 0.2).offset_held_deg, 0.2);
  EXPECT_GT(At(r, 3.0).offset_held_deg, 5.0);
  // The figures are the steady turn's: with the lean and steer they give (rates zero) and the
  // torque they say, A·x + B·u = 0 and u = K·(x + e) for e = 1° of roll offset.
  const GainScheduleEvaluator e(s);
  for (const auto& sp : r.speeds) {
    const Vector4 x(sp.offset_lean_per_deg * kDegToRad, sp.offset_steer_per_deg * kDegToRad, 0, 0);
    const double u = sp.offset_torque_per_deg;
    EXPECT_LT((s.model.A(sp.v) * x + s.model.B() * u).norm(), 1e-9 * (1 + std::abs(u))) << sp.v;
    EXPECT_NEAR((e.Evaluate(sp.v).K * (x + Vector4(kDegToRad, 0, 0, 0)))(0), u, 1e-9 * (1 + std::abs(u))) << sp.v;
  }
  EXPECT_TRUE(j["speeds"][0]["roll_offset"].contains("held_deg"));
}

}  // namespace
}  // namespace riderless::gains
