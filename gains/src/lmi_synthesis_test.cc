#include "riderless/gains/lmi_synthesis.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule_evaluator.h"

namespace riderless::gains {
namespace {

SynthesisOptions SmallDesign() {
  SynthesisOptions o;
  o.v_min = 1.5;
  o.v_max = 2.5;
  o.grid_intervals = 10;
  return o;
}

TEST(LmiSynthesisTest, PaperDiskRadius) {
  EXPECT_DOUBLE_EQ(PaperDiskRadius(20.0, 0.6), 25.0);
}

TEST(LmiSynthesisTest, ProblemSize) {
  const std::vector<double> speeds{1.0, 1.5, 2.0};
  SynthesisOptions grid_only = SmallDesign();
  grid_only.segment_conditions = false;
  const LmiProblem p = BuildLmiProblem(model::PaperPrototype(), speeds, grid_only);
  EXPECT_EQ(p.sdp.num_variables(), 3 * 15);
  // Per point: positivity, disk, sector, objective (no y-bound by default), and 2 rate
  // blocks per adjacent segment (2 at the ends, 4 inside).
  EXPECT_EQ(p.sdp.num_blocks(), 3 * 4 + 2 + 4 + 2);
  int rate = 0;
  for (LmiFamily f : p.block_family) rate += f == LmiFamily::kRate;
  EXPECT_EQ(rate, 8);
  // With the segment conditions (the default), per segment and interior Bernstein
  // coefficient (2 of them): rate ±, disk, sector.
  const LmiProblem whole = BuildLmiProblem(model::PaperPrototype(), speeds, SmallDesign());
  EXPECT_EQ(whole.sdp.num_variables(), 3 * 15);
  EXPECT_EQ(whole.sdp.num_blocks(), p.sdp.num_blocks() + 2 * 2 * 4);
  int sector = 0;
  for (LmiFamily f : whole.block_family) sector += f == LmiFamily::kSector;
  EXPECT_EQ(sector, 3 + 2 * 2);
  SynthesisOptions o = grid_only;
  o.y_max = 1e4;
  o.two_sided_rate = false;  // the paper's forward differences (+ backward at the last point)
  const LmiProblem q = BuildLmiProblem(model::PaperPrototype(), speeds, o);
  EXPECT_EQ(q.sdp.num_blocks(), 3 * 5 + 2 + 2 + 2);
}

TEST(LmiSynthesisTest, SmallGridIsFeasibleAndTheCheckPasses) {
  const SynthesisResult r = Synthesize(model::PaperPrototype(), SmallDesign());
  const GainSchedule& s = r.schedule;
  ASSERT_GE(s.speeds.size(), 11u);
  EXPECT_TRUE(r.check.passed) << FormatCheckReport(r.check, true);
  EXPECT_EQ(s.certified_range[0], 1.5);
  EXPECT_EQ(s.certified_range[1], 2.5);
  EXPECT_GE(r.check.worst_damping, 0.6 - 1e-6);
  EXPECT_LE(r.check.max_abs_lambda, 25.0 * (1 + 1e-6));
  EXPECT_LT(r.check.max_real_part, 0.0);
  EXPECT_TRUE(r.check.rate_ok);
  EXPECT_TRUE(r.check.proof.proved);  // the segment conditions make it provable
  EXPECT_TRUE(s.design.segment_conditions);
  EXPECT_EQ(s.design.disk_radius, 25.0);
  EXPECT_EQ(s.schedule_id, ComputeScheduleId(s));
  // The schedule survives its own file format.
  const GainSchedule back = ParseGainSchedule(SerializeGainSchedule(s), "mem");
  EXPECT_EQ(back.K.size(), s.K.size());
}

TEST(LmiSynthesisTest, RefinesTheSegmentsTheProofCannotProve) {
  // With the LMIs at the grid points only, the first round's check passes on the fine grid
  // but the proof fails between the grid points: those segments are halved for the next.
  SynthesisOptions o = SmallDesign();
  o.segment_conditions = false;
  o.max_refinements = 1;
  const SynthesisResult r = Synthesize(model::PaperPrototype(), o);
  ASSERT_EQ(r.solves.size(), 2u);
  EXPECT_EQ(r.solves[0].grid_points, 11);
  EXPECT_GT(r.solves[1].grid_points, 11);
  EXPECT_FALSE(r.schedule.design.segment_conditions);
  // What is certified is what is proved.
  for (const SegmentProof& sp : r.check.proof.segments) {
    if (!sp.proved) {
      EXPECT_TRUE(sp.v_hi <= r.schedule.certified_range[0] || sp.v_lo >= r.schedule.certified_range[1])
          << sp.segment;
    }
  }
}

TEST(LmiSynthesisTest, InfeasibleSettingsNameTheConstraintFamily) {
  SynthesisOptions o = SmallDesign();
  o.grid_intervals = 4;
  o.max_refinements = 0;
  o.omega_n = 0.5;  // a pole disk of radius 0.625 rad/s
  try {
    Synthesize(model::PaperPrototype(), o);
    FAIL() << "a disk of radius 0.625 rad/s was accepted";
  } catch (const InfeasibleDesign& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("disk (9)"), std::string::npos) << what;
    EXPECT_NE(what.find("--omega-n"), std::string::npos) << what;
    ASSERT_FALSE(e.culprits().empty());
    EXPECT_EQ(e.culprits().front(), LmiFamily::kDisk);
  }
}

// SDPA 7 (Debian 12) calls the nominal design on [0.2, 2] m/s, N = 10, infeasible (pdINF);
// CSDP and DSDP solve it and the check proves the result. One solver's failure is no proof:
// Synthesize hands the same LMIs to CSDP before it says "infeasible" (issue 29's finding).
TEST(LmiSynthesisTest, OneSolversFailureIsNotCalledInfeasible) {
  SynthesisOptions o;
  o.v_min = 0.2;
  o.v_max = 2.0;
  o.grid_intervals = 10;
  o.max_refinements = 0;
  std::vector<std::string> progress;
  o.progress = [&](const std::string& line) { progress.push_back(line); };
  const SynthesisResult r = Synthesize(model::PaperPrototype(), o);
  EXPECT_TRUE(r.check.passed);
  bool said = false;
  for (const auto& line : progress) said = said || line.find("sdpa found no solution") != std::string::npos;
  if (said) {
    EXPECT_EQ(r.schedule.design.solver, "csdp");
    ASSERT_EQ(r.solves.size(), 2u);  // the failed attempt is on record
    EXPECT_EQ(r.solves.front().solver, "sdpa");
  } else {
    std::printf("note: SDPA solved [0.2, 2] m/s, N = 10, this time: the fallback was not exercised\n");
  }
  // A solver asked for by name is judged alone: no fallback from DSDP or CSDP.
  SynthesisOptions named = o;
  named.solver = "dsdp";
  EXPECT_EQ(Synthesize(model::PaperPrototype(), named).schedule.design.solver, "dsdp");
  // A design robust to a model box, with the default solver, holds at the box's corners.
  o.v_min = 1.5;
  o.v_max = 2.5;
  o.model_box = model::ParseModelBox("gravity=0.27,stiffness=0.15");
  const SynthesisResult box = Synthesize(model::PaperPrototype(), o);
  EXPECT_EQ(model::FormatModelBox(box.schedule.design.model_box), "gravity=0.27,stiffness=0.15");
  const GainScheduleEvaluator e(box.schedule);
  for (const model::LpvModel& m : model::ModelBoxVertices(model::PaperPrototype(), o.model_box)) {
    for (const double v : box.schedule.speeds) {  // the LMIs hold at the grid points
      const Eigen::Matrix4d a = m.A(v) + m.B() * e.Evaluate(v).K;
      EXPECT_LT(Eigen::EigenSolver<Eigen::Matrix4d>(a, false).eigenvalues().real().maxCoeff(), -0.3)
          << m.name() << " at " << v;  // the rate LMI's guaranteed decay α = 0.3
    }
  }
}

TEST(LmiSynthesisTest, RejectsBadOptions) {
  SynthesisOptions o = SmallDesign();
  o.zeta = 1.0;
  EXPECT_THROW(Synthesize(model::PaperPrototype(), o), std::invalid_argument);
  o = SmallDesign();
  o.v_max = o.v_min;
  EXPECT_THROW(Synthesize(model::PaperPrototype(), o), std::invalid_argument);
  o = SmallDesign();
  o.solver = "mosek";
  EXPECT_THROW(Synthesize(model::PaperPrototype(), o), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
