// The design for a command delay (issue 26, item 5): the LMIs' promise checked on the sampled
// loop they were written for, the margin against the paper-style schedule's, and the file.

#include "riderless/gains/held_input_design.h"

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule_evaluator.h"

namespace riderless::gains {
namespace {

constexpr double kT = 0.01;

// 100 ms round trip: below the shipped schedule's margin at these speeds (110–116 ms) and the
// delays a radio link's tail reaches.
HeldInputDesignOptions HundredMs() {
  HeldInputDesignOptions o;
  o.delay_s = 0.1;
  o.delay_step_s = 0.01;
  return o;
}

const HeldInputDesign& Design() {
  static const HeldInputDesign d =
      DesignHeldInputFeedback(model::PaperPrototype(), {1.0, 1.2, 1.4}, HundredMs());
  return d;
}

TEST(HeldInputDesign, HoldsAtEveryDelayUpToTheDesignsAndWidensTheMargin) {
  const model::LpvModel m = model::PaperPrototype();
  const GainSchedule shipped = ParseGainScheduleFile(RIDERLESS_GAINS_SCHEDULES "/paper-prototype.json");
  const GainScheduleEvaluator plain(shipped);
  ASSERT_EQ(Design().gains.size(), 3u);
  for (const HeldInputGains& g : Design().gains) {
    ASSERT_EQ(g.held.size(), 11u) << "100 ms is 10 whole periods, so 11 held inputs";
    // Every delay of [0, D] at 1 ms, not only the LMIs' 10 ms grid.
    for (int ms = 0; ms <= 100; ++ms) {
      EXPECT_LT(DelayedSpectralRadius(m.A(g.v), m.B(), g.k, g.held, kT, ms * 1e-3), 1.0)
          << "v " << g.v << " delay " << ms << " ms";
    }
    const double held_margin = DelayMargin(m.A(g.v), m.B(), g.k, g.held, {}).value();
    const double plain_margin = DelayMargin(m.A(g.v), m.B(), plain.Evaluate(g.v).K).value();
    // Measured: 136–149 ms against the shipped schedule's 110–119 ms.
    EXPECT_GT(held_margin, plain_margin + 0.015) << "v " << g.v << " plain " << plain_margin;
  }
}

// The LMIs' one Lyapunov matrix per speed for every delay of the grid: at a design speed the
// loop decays whichever of the grid's delays each period sees (the model's own switching:
// each period's command acts at its own τ_k; a real link that delivers two commands in one
// period is outside it). 3000 periods of delays drawn at random from the 10 ms grid.
TEST(HeldInputDesign, DecaysWhenTheDelayJumpsAmongTheGridsEveryPeriod) {
  const model::LpvModel m = model::PaperPrototype();
  std::mt19937 random(26);
  std::uniform_int_distribution<int> period(0, 10);
  for (const HeldInputGains& g : Design().gains) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(4 + static_cast<int>(g.held.size()));
    z(0) = 0.04;
    const double start = z.norm();
    for (int k = 0; k < 3000; ++k) {
      z = DelayedClosedLoop(m.A(g.v), m.B(), g.k, g.held, kT, period(random) * kT) * z;
    }
    EXPECT_LT(z.norm(), 1e-3 * start) << "v " << g.v;
  }
}

TEST(HeldInputDesign, TheScheduleFileCarriesTheHeldGainsAndTheCheckCertifiesIt) {
  const model::LpvModel m = model::PaperPrototype();
  CheckReport check;
  const GainSchedule s = HeldInputSchedule(m, Design(), HundredMs(), "held", &check);
  EXPECT_TRUE(check.passed);
  EXPECT_DOUBLE_EQ(check.design_delay_ms, 100.0);
  EXPECT_LT(check.max_delayed_radius, 1.0);
  EXPECT_DOUBLE_EQ(s.certified_range[0], 1.0);
  EXPECT_DOUBLE_EQ(s.certified_range[1], 1.4);
  const GainSchedule back = ParseGainSchedule(SerializeGainSchedule(s), "round trip");
  ASSERT_EQ(back.held.size(), 3u);
  EXPECT_EQ(back.held[1], Design().gains[1].held);
  EXPECT_DOUBLE_EQ(back.design.delay_ms, 100.0);
  EXPECT_EQ(back.schedule_id, s.schedule_id);
  // The evaluator gives the controller the grid's gains there, linear between.
  const GainScheduleEvaluator eval(back);
  std::array<double, kMaxHeldInputs> held{};
  ASSERT_EQ(eval.EvaluateHeld(1.2, &held), 11);
  EXPECT_DOUBLE_EQ(held[0], Design().gains[1].held[0]);
  eval.EvaluateHeld(1.1, &held);
  EXPECT_NEAR(held[2], 0.5 * (Design().gains[0].held[2] + Design().gains[1].held[2]), 1e-12);
  // A check of the same gains without the held ones (the plain law u = K x) is another loop.
  GainSchedule without = back;
  without.held.clear();
  without.design.delay_ms = 0;
  EXPECT_NE(ComputeScheduleId(without), back.schedule_id);
}

TEST(HeldInputDesign, RefusesOptionsOutOfRange) {
  const model::LpvModel m = model::PaperPrototype();
  HeldInputDesignOptions o = HundredMs();
  EXPECT_THROW(DesignHeldInputFeedback(m, {1.0}, o), std::invalid_argument);
  EXPECT_THROW(DesignHeldInputFeedback(m, {1.7, 1.0}, o), std::invalid_argument);
  o.delay_s = 0;
  EXPECT_THROW(DesignHeldInputFeedback(m, {1.0, 1.7}, o), std::invalid_argument);
  o = HundredMs();
  o.delay_s = 0.32;  // 33 held inputs: more than the controller remembers
  EXPECT_THROW(DesignHeldInputFeedback(m, {1.0, 1.7}, o), std::invalid_argument);
  o = HundredMs();
  o.delay_step_s = 0.15;  // longer than D
  EXPECT_THROW(DesignHeldInputFeedback(m, {1.0, 1.7}, o), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
