#pragma once

/// @file
/// A proof that a gain schedule's design conditions hold at every speed of each grid
/// segment, not only at the speeds the fine check samples. Needs no SDP solver: it verifies
/// the schedule's own numbers (Y_j, K̄_j, the model's A0, A1, A2, B), whoever computed them.
/// Not for the real-time path (the controller runs it, with the check, before accepting a
/// schedule).
///
/// What is proved, for each segment [v_j, v_j+1] and every v in it, with Y(v), K̄(v) linear
/// between the grid points (the file's interpolation; for "linear-K", K̄(v) = K(v)·Y(v)),
/// M(v) = A(v)·Y(v) + B·K̄(v) = (A(v) + B·K(v))·Y(v) and L = M + Mᵀ:
///   (7)  Y(v) ≻ 0
///   (8)  L(v) ± ρ·Y'_j + 2α·Y(v) ≺ 0, both signs, Y'_j = (Y_j+1 − Y_j)/(v_j+1 − v_j),
///        α = design.decay_rate: V = xᵀY(v)⁻¹x falls at least as e^(−2αt) for every speed
///        history inside the proved segments with |v̇| ≤ ρ (Y is continuous and piecewise
///        linear in v, so V is too, with these one-sided derivatives)
///   (9)  [[−r·Y, M], [Mᵀ, −r·Y]] ≺ 0: every pole of A(v) + B·K(v) has |λ| < r
///   (10) [[s·L, c·(M − Mᵀ)], [c·(Mᵀ − M), s·L]] ≺ 0, s = √(1 − ζ²), c = ζ: every pole has
///        damping > ζ (Chilali and Gahinet's LMI regions, with Y(v) as the certificate).
/// On a segment (v = v_j + t·h, t ∈ [0, 1]) each matrix is a polynomial in t of degree ≤ 3
/// (A is quadratic in v, Y and K̄ linear). Written in the Bernstein basis of degree d,
/// F(t) = Σ_k C_k·b_k(t) with b_k ≥ 0 and Σ b_k = 1, so every C_k ≺ 0 implies F(t) ≺ 0 on
/// the whole segment. The C_k are computed with a bound on their rounding error
/// (bounded_matrix.h), congruent by W = chol(Y(v_mid))⁻¹ (exactly invertible, so
/// definiteness is unchanged and the margins are in 1/s like the check's), and each one is
/// shown negative definite by a floating-point Cholesky certificate whose own error is
/// bounded (Higham's Theorem 10.3). Where a coefficient is not negative, the segment is
/// halved and each half proved again (up to ProofOptions::max_halvings times).

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/step_time.h"
#include "riderless/model/lpv_model.h"

namespace riderless::gains {

/// The conditions proved on each segment, in the order of SegmentProof::margins.
enum class ProofCondition { kPositivity, kRatePlus, kRateMinus, kDisk, kSector };
inline constexpr int kProofConditions = 5;
/// "positivity (7)", "rate (8) +rho", "rate (8) -rho", "disk (9)", "sector (10)".
const char* ToString(ProofCondition condition);
/// "positivity", "rate_plus", "rate_minus", "disk", "sector" (JSON keys).
const char* Key(ProofCondition condition);

struct ProofOptions {
  /// A segment whose Bernstein coefficients are not all negative definite is halved, and
  /// the halves again, at most this many times (2⁶ = 64 pieces).
  int max_halvings = 6;
  /// Halve every segment at least this many times before testing its coefficients: the
  /// pieces' coefficients are nearer the polynomial's values, so the margins come out
  /// tighter (closer to the conditions' true worst values), at 2^k times the cost.
  int min_halvings = 0;
};

/// One segment's proof.
struct SegmentProof {
  int segment = 0;  ///< j: [v_j, v_j+1]
  double v_lo = 0.0, v_hi = 0.0;
  bool proved = false;
  /// Per condition: a proved upper bound on the largest eigenvalue of every (normalised)
  /// Bernstein coefficient matrix over the segment's pieces — 1/s for (8)–(10), and for (7)
  /// the bound on λ_max(−W·Y·Wᵀ) (dimensionless, about −1). < 0: proved. NaN where a
  /// condition could not be proved.
  std::array<double, kProofConditions> margins{};
  /// The largest of `margins` (NaN when not proved).
  double margin = 0.0;
  /// How many pieces the segment was proved in (1: the whole segment at once).
  int pieces = 1;
  /// When not proved: the first condition that failed, the piece of the segment where it
  /// did (the whole segment, or a part after halving), and the computed largest eigenvalue
  /// there (of the condition at the piece's middle speed, or of its worst coefficient,
  /// whichever is larger; ≥ 0: the condition fails there in double arithmetic too).
  std::string failed;
  double failed_lo = 0.0, failed_hi = 0.0;
  double failed_estimate = 0.0;
};

struct ProofReport {
  bool proved = false;  ///< every segment proved
  std::string method;   ///< what was proved and how, in one paragraph
  double decay_rate = 0.0, rho = 0.0, zeta = 0.0, disk_radius = 0.0;  ///< proved against
  std::vector<SegmentProof> segments;
  /// Worst (largest) margin over all proved segments per condition, and overall.
  std::array<double, kProofConditions> worst_margins{};
  double worst_margin = 0.0;
  int worst_segment = -1;
  int refined_segments = 0;  ///< segments that needed more than one piece
  int unproved_segments = 0;
  StepTime time;  ///< the proof's own time
};

/// Proves `schedule`'s design conditions on every segment of its grid, for the bicycle
/// `model` (normally the schedule's own). Throws std::invalid_argument for bad options.
ProofReport ProveSchedule(const GainSchedule& schedule, const model::LpvModel& model,
                          const ProofOptions& options = {});

/// The unproved segments merged into speed ranges [lo, hi] (m/s), in order.
std::vector<std::pair<double, double>> UnprovedRanges(const ProofReport& proof);

/// The proof's lines of a check summary (each starts with two spaces and ends with a
/// newline): how many segments, the worst margins, the time, each unproved segment (at most
/// five) with the condition and the piece where it failed.
std::string FormatProofReport(const ProofReport& proof);

}  // namespace riderless::gains
