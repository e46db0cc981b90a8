// The shipped schedules for the paper's prototype: gains/schedules/paper-prototype.json (the
// least-gain design) and paper-gain-size.json (the same LMIs, the objective weighted to the
// paper's gain size). Each parses, passes its own check and proof on its certified range, is
// for the paper's model, and regenerating it with the settings it records gives the same
// gains.

#include <cmath>

#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/lmi_synthesis.h"
#include "riderless/gains/schedule_check.h"

namespace riderless::gains {
namespace {

const std::string kLeastGain = RIDERLESS_GAINS_SCHEDULES "/paper-prototype.json";
const std::string kPaperGain = RIDERLESS_GAINS_SCHEDULES "/paper-gain-size.json";

class ShippedSchedule : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedSchedule, ParsesAndIsForThePapersPrototype) {
  const GainSchedule s = ParseGainScheduleFile(GetParam());
  EXPECT_NO_THROW(RequireSameModel(s, model::PaperPrototype(), GetParam()));
  EXPECT_EQ(s.interpolation, Interpolation::kPaper);
  EXPECT_EQ(s.design.zeta, 0.6);
  EXPECT_EQ(s.design.omega_n, 20.0);
  EXPECT_EQ(s.design.rho, 0.5);
  EXPECT_EQ(s.design.v_max, 5.0);
  EXPECT_EQ(s.design.actuator_limit, 1.5);
  EXPECT_TRUE(s.design.segment_conditions);
  EXPECT_EQ(ComputeScheduleId(s), s.schedule_id);
}

TEST_P(ShippedSchedule, PassesItsCheckAndIsProvedOnEverySegment) {
  const GainSchedule s = ParseGainScheduleFile(GetParam());
  const CheckReport r = CheckSchedule(s, model::PaperPrototype());
  EXPECT_TRUE(r.passed) << FormatCheckReport(r, true);
  EXPECT_EQ(r.certified.first, s.certified_range[0]);
  EXPECT_EQ(r.certified.second, s.certified_range[1]);
  EXPECT_TRUE(r.proof.proved);
  ASSERT_EQ(r.proof.segments.size(), s.speeds.size() - 1);
  for (const SegmentProof& sp : r.proof.segments) {
    EXPECT_TRUE(sp.proved) << sp.segment << ": " << sp.failed;
    EXPECT_LT(sp.margin, 0.0);
  }
  EXPECT_TRUE(r.unproved.empty());
}

// Regenerating gives the same gains. Tolerance: the solver stops at a relative duality gap
// of ~1e-7 (SDPA's epsilonStar), which moves Y and K̄ by ~1e-7 relative; K = K̄·Y⁻¹
// amplifies that by at most cond(Y) (≤ ~1e3 here), so 1e-4 of the largest gain component
// is a bound a correct rebuild meets with room to spare (on this machine the difference is
// exactly 0), while any change to the formulation or the model moves the gains by ≫ 1e-4.
TEST_P(ShippedSchedule, RegeneratingGivesTheSameGains) {
  const GainSchedule shipped = ParseGainScheduleFile(GetParam());
  SynthesisOptions o;
  const DesignParameters& d = shipped.design;
  o.v_min = d.v_min;
  o.v_max = d.v_max;
  o.grid_intervals = d.grid_intervals;
  o.rho = d.rho;
  o.zeta = d.zeta;
  o.omega_n = d.omega_n;
  o.disk_radius = d.disk_radius;
  o.actuator_limit = d.actuator_limit;
  o.margin = d.margin;
  o.y_max = d.y_max;
  o.trace_weight = d.trace_weight;
  o.two_sided_rate = d.two_sided_rate;
  o.segment_conditions = d.segment_conditions;
  o.decay_rate = d.decay_rate;
  o.state_scale = d.state_scale;
  o.solver = d.solver;
  o.label = shipped.label;
  o.max_refinements = d.refinements;
  const SynthesisResult r = Synthesize(model::PaperPrototype(), o);
  ASSERT_EQ(r.schedule.speeds, shipped.speeds);
  double scale = 0.0;
  for (const auto& k : shipped.K) scale = std::max(scale, k.cwiseAbs().maxCoeff());
  for (size_t j = 0; j < shipped.K.size(); ++j) {
    EXPECT_LT((r.schedule.K[j] - shipped.K[j]).cwiseAbs().maxCoeff(), 1e-4 * scale)
        << "v = " << shipped.speeds[j] << ": " << r.schedule.K[j] << " vs " << shipped.K[j];
  }
  EXPECT_EQ(r.schedule.certified_range, shipped.certified_range);
}

INSTANTIATE_TEST_SUITE_P(Both, ShippedSchedule, ::testing::Values(kLeastGain, kPaperGain),
                         [](const auto& info) { return info.index == 0 ? "LeastGain" : "PaperGainSize"; });

// The paper's experiment: φ(0) = −2.25° between 1.0 and 2.1 m/s within the 1.5 N·m limit.
TEST(PaperScheduleTest, TheLeastGainScheduleStaysWithinTheActuatorForThePapersStart) {
  const GainScheduleEvaluator e(ParseGainScheduleFile(kLeastGain));
  for (double v = 1.0; v <= 2.1; v += 0.01) {
    EXPECT_LT(std::abs(e.Evaluate(v).K(0) * 2.25 * M_PI / 180.0), 1.5) << v;
  }
}

// Fig. 16: "k_φ takes values between −25 and −35 N·m/rad when the speed ranges between
// 2.1 and 1.6 m/s" (the paper's sign is u = −K·x; the file's is u = K·x).
TEST(PaperScheduleTest, ThePaperSizedScheduleHasThePapersRollGain) {
  const GainSchedule s = ParseGainScheduleFile(kPaperGain);
  EXPECT_EQ(s.design.trace_weight, 100.0);
  const GainScheduleEvaluator e(s);
  for (double v = 1.6; v <= 2.1 + 1e-9; v += 0.01) {
    const double paper_sign = -e.Evaluate(v).K(0);
    EXPECT_LE(paper_sign, -25.0) << v;
    EXPECT_GE(paper_sign, -35.0) << v;
  }
  // And about twice the least-gain schedule's.
  const GainScheduleEvaluator least(ParseGainScheduleFile(kLeastGain));
  EXPECT_GT(e.Evaluate(1.6).K(0), 1.5 * least.Evaluate(1.6).K(0));
}

}  // namespace
}  // namespace riderless::gains
