// The segment proof: a schedule designed with the segment conditions is proved on every
// segment; its margins bound the conditions at every speed of the segment (a check of the
// Bernstein algebra against plain evaluation); a grid-point-only design is not proved where
// its conditions really fail between the grid points; halving proves what the whole
// segment's coefficients cannot.

#include "riderless/gains/segment_proof.h"

#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/lmi_synthesis.h"

namespace riderless::gains {
namespace {

SynthesisOptions Small(bool segment_conditions) {
  SynthesisOptions o;
  o.v_min = 1.5;
  o.v_max = 2.5;
  o.grid_intervals = 10;
  o.segment_conditions = segment_conditions;
  o.max_refinements = 0;
  return o;
}

const GainSchedule& Designed() {
  static const GainSchedule s = Synthesize(model::PaperPrototype(), Small(true)).schedule;
  return s;
}

TEST(SegmentProofTest, ProvesADesignedScheduleOnEverySegment) {
  const ProofReport p = ProveSchedule(Designed(), Designed().model);
  EXPECT_TRUE(p.proved);
  ASSERT_EQ(p.segments.size(), 10u);
  for (const SegmentProof& s : p.segments) {
    EXPECT_TRUE(s.proved) << s.segment << ": " << s.failed;
    EXPECT_LT(s.margin, 0.0);
    for (double m : s.margins) EXPECT_LT(m, 0.0);
    EXPECT_EQ(s.margin, *std::max_element(s.margins.begin(), s.margins.end()));
  }
  EXPECT_EQ(p.unproved_segments, 0);
  EXPECT_LT(p.worst_margin, 0.0);
  EXPECT_EQ(p.decay_rate, Designed().design.decay_rate);
  EXPECT_NE(p.method.find("Bernstein"), std::string::npos);
}

// λ_max of W·F·Wᵀ for the condition `c` at speed v of segment j, in plain double arithmetic,
// W = chol(Y(v_mid))⁻¹ as the proof normalises a segment it proves in one piece.
double ConditionAt(const GainSchedule& s, int j, ProofCondition c, double v) {
  const GainScheduleEvaluator e(s);
  Matrix4 y, kbar, ym;
  RowVector4 kb, kbm;
  e.Interpolants(v, &y, &kb);
  e.Interpolants(0.5 * (s.speeds[j] + s.speeds[j + 1]), &ym, &kbm);
  const Matrix4 w = ym.llt().matrixL().solve(Matrix4::Identity());
  const Matrix4 m = s.model.A(v) * y + s.model.B() * kb;
  const Matrix4 l = m + m.transpose();
  const Matrix4 slope = (s.Y[j + 1] - s.Y[j]) / (s.speeds[j + 1] - s.speeds[j]);
  const double rho = s.design.rho, a2 = 2 * s.design.decay_rate, r = s.design.disk_radius;
  const double zs = std::sqrt(1 - s.design.zeta * s.design.zeta), zc = s.design.zeta;
  Eigen::MatrixXd f;
  switch (c) {
    case ProofCondition::kPositivity: f = -y; break;
    case ProofCondition::kRatePlus: f = l + rho * slope + a2 * y; break;
    case ProofCondition::kRateMinus: f = l - rho * slope + a2 * y; break;
    case ProofCondition::kDisk:
      f.resize(8, 8);
      f << -r * y, m, m.transpose(), -r * y;
      break;
    case ProofCondition::kSector:
      f.resize(8, 8);
      f << zs * l, zc * (m - m.transpose()), zc * (m.transpose() - m), zs * l;
      break;
  }
  Eigen::MatrixXd ww = Eigen::MatrixXd::Zero(f.rows(), f.rows());
  for (int b = 0; b < f.rows() / 4; ++b) ww.block(4 * b, 4 * b, 4, 4) = w;
  const Eigen::MatrixXd x = ww * f * ww.transpose();
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (x + x.transpose())).eigenvalues().maxCoeff();
}

TEST(SegmentProofTest, TheMarginBoundsTheConditionAtEverySpeedOfTheSegment) {
  // F(t) = Σ C_k b_k(t) is a convex combination of the coefficients, so W·F(t)·Wᵀ can be no
  // larger than the largest coefficient bound: the margin. An error in the Bernstein
  // coefficients (the blossom of A, the degree elevation, the products) would break this.
  const GainSchedule& s = Designed();
  const ProofReport p = ProveSchedule(s, s.model);
  int compared = 0;
  for (const SegmentProof& sp : p.segments) {
    if (sp.pieces != 1) continue;
    for (int c = 0; c < kProofConditions; ++c) {
      double worst = -1e300;
      for (int i = 0; i <= 40; ++i) {
        const double v = sp.v_lo + (sp.v_hi - sp.v_lo) * i / 40.0;
        worst = std::max(worst, ConditionAt(s, sp.segment, static_cast<ProofCondition>(c), v));
      }
      EXPECT_LE(worst, sp.margins[c] + 1e-9 * std::abs(sp.margins[c]))
          << "segment " << sp.segment << ", " << ToString(static_cast<ProofCondition>(c));
      ++compared;
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(SegmentProofTest, AGridPointDesignIsNotProvedWhereItFailsBetweenTheGridPoints) {
  // The paper's way: (8)–(10) at the grid points only. The least-gain solution sits on the
  // boundary of the sector and of the decay-rate condition at every grid point, and between
  // them the interpolated Y no longer satisfies them.
  const GainSchedule s = Synthesize(model::PaperPrototype(), Small(false)).schedule;
  const ProofReport p = ProveSchedule(s, s.model);
  EXPECT_FALSE(p.proved);
  EXPECT_GT(p.unproved_segments, 0);
  for (const SegmentProof& sp : p.segments) {
    if (sp.proved) continue;
    EXPECT_FALSE(sp.failed.empty());
    EXPECT_TRUE(std::isnan(sp.margin));
    EXPECT_GE(sp.failed_lo, sp.v_lo);
    EXPECT_LE(sp.failed_hi, sp.v_hi);
    // Where it is not proved the condition really fails (the estimate is that of the
    // condition itself at the piece's middle): nothing sound was thrown away.
    EXPECT_GT(sp.failed_estimate, 0.0) << sp.segment << ": " << sp.failed;
  }
}

TEST(SegmentProofTest, HalvingProvesWhatTheWholeSegmentCannot) {
  // Designed for ζ = 0.6 on segments of 0.25 m/s, whose interior Bernstein coefficients are
  // the active constraints of the design, and proved against ζ = 0.603: the whole segment's
  // coefficients no longer all are negative, but the sector holds on it, as the halves'
  // coefficients (closer to the polynomial's values) show.
  SynthesisOptions o = Small(true);
  o.grid_intervals = 4;
  GainSchedule s = Synthesize(model::PaperPrototype(), o).schedule;
  s.design.zeta = 0.603;
  ProofOptions whole;
  whole.max_halvings = 0;
  const ProofReport once = ProveSchedule(s, s.model, whole);
  const ProofReport halved = ProveSchedule(s, s.model);
  EXPECT_EQ(once.unproved_segments, 4);
  EXPECT_TRUE(halved.proved);
  EXPECT_EQ(halved.refined_segments, 4);
  for (size_t j = 0; j < once.segments.size(); ++j) {
    EXPECT_EQ(once.segments[j].failed, "sector (10)");
    EXPECT_EQ(once.segments[j].failed_lo, s.speeds[j]);
    EXPECT_EQ(once.segments[j].failed_hi, s.speeds[j + 1]);
    EXPECT_GE(halved.segments[j].pieces, 2);
    EXPECT_LT(halved.segments[j].margins[static_cast<int>(ProofCondition::kSector)], 0.0);
  }
}

TEST(SegmentProofTest, ShorterPiecesGiveTighterMargins) {
  // The design makes the whole segment's interior coefficients its active constraints, so
  // their margin is about ε; on quarter segments the coefficients are nearer the values.
  const ProofReport once = ProveSchedule(Designed(), Designed().model);
  ProofOptions quarters;
  quarters.min_halvings = 2;
  const ProofReport fine = ProveSchedule(Designed(), Designed().model, quarters);
  EXPECT_TRUE(fine.proved);
  EXPECT_EQ(fine.refined_segments, 0);  // the minimum halvings are not "needed" ones
  for (const SegmentProof& sp : fine.segments) EXPECT_EQ(sp.pieces, 4);
  for (int c : {static_cast<int>(ProofCondition::kRatePlus), static_cast<int>(ProofCondition::kSector)}) {
    EXPECT_LT(fine.worst_margins[c], once.worst_margins[c]) << ToString(static_cast<ProofCondition>(c));
  }
}

TEST(SegmentProofTest, RejectsBadOptions) {
  ProofOptions o;
  o.max_halvings = -1;
  EXPECT_THROW(ProveSchedule(Designed(), Designed().model, o), std::invalid_argument);
  o = ProofOptions{};
  o.min_halvings = 11;
  EXPECT_THROW(ProveSchedule(Designed(), Designed().model, o), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
