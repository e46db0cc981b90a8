#pragma once

/// @file
/// The paper's gridded LMI design (Cerone et al. 2010, eqs. 7–10) built as one block-diagonal
/// SDP and solved with CSDP, SDPA or DSDP. Not for the real-time path.
///
/// Unknowns at each grid speed v_j, j = 0..N: Y_j (4x4 symmetric), K̄_j (1x4), and t_j (the
/// epigraph of the objective). Constraints at each v_j, with M_j = A(v_j)Y_j + B K̄_j,
/// L_j = M_j + M_jᵀ and ε = margin:
/// (All of this in the scaled state of SynthesisOptions::state_scale.)
///   positivity (7)   Y_j ⪰ I                          (fixes the scale: every constraint
///                                                       below is homogeneous in (Y, K̄))
///   y-bound          Y_j ⪯ y_max·I                    (so cond(Y_j) ≤ y_max)
///   rate (8)         L_j ± ρ (Y_{s+1} − Y_s)/h_s + 2αY_j ⪯ −εI for both signs and for the segments s
///                    on both sides of v_j (s = j−1 and s = j where they exist). The paper has
///                    only the forward difference (s = j); the backward one adds the last
///                    point v_N (which has no forward difference) and makes the interpolated
///                    Y(v) satisfy (8) at both ends of every segment.
///   disk (9)         [[−rY_j, M_j], [M_jᵀ, −rY_j]] ⪯ −εI     (|λ| ≤ r)
///   sector (10)      [[sL_j, c(M_j − M_jᵀ)], [c(M_jᵀ − M_j), sL_j]] ⪯ −εI,
///                    s = √(1 − ζ²), c = ζ                    (damping ≥ ζ)
///   objective        [[t_j, K̄_j], [K̄_jᵀ, Y_j]] ⪰ 0  ⇔  K_j Y_j K_jᵀ ≤ t_j
/// and, with segment_conditions, per segment [v_j, v_j+1]: (8), (9), (10) for the interior
/// Bernstein coefficients k = 1, 2 of the cubic M(t) = A(v(t))Y(t) + B K̄(t), t ∈ [0, 1]:
///   M_1 = (2 A_m Y_j + A_j Y_j+1)/3 + B (2K̄_j + K̄_j+1)/3, Y_1 = (2Y_j + Y_j+1)/3,
///   M_2 = (A_j+1 Y_j + 2 A_m Y_j+1)/3 + B (K̄_j + 2K̄_j+1)/3, Y_2 = (Y_j + 2Y_j+1)/3,
/// A_m = A0 + A1 (v_j + v_j+1)/2 + A2 v_j v_j+1 (the blossom of A). With the grid-point
/// LMIs (k = 0, 3) every coefficient of each condition is ⪯ −εI, which makes the condition
/// hold on the whole segment (the Bernstein basis is non-negative and sums to one).
/// Objective: minimise the speed-average of t_j (trapezoid weights). K Y Kᵀ is the largest
/// u² over the ellipsoid {x: xᵀY⁻¹x ≤ 1}, which contains the unit ball since Y ⪰ I; so this
/// minimises a bound on |K|² and on the torque, and keeps Y small: gains no larger than
/// the region needs, and a well-conditioned K = K̄Y⁻¹ (see gains/README.md).

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/gains/sdp_problem.h"
#include "riderless/gains/sdp_solver.h"
#include "riderless/model/lpv_model.h"
#include "riderless/model/model_box.h"

namespace riderless::gains {

/// The disk radius the paper's constants give: r = ω_n/√(1 − ζ²) (its eq. 9). With the
/// sector ζ this is the disk on whose edge a pole of damping exactly ζ has imaginary part
/// ω_n; so the paper's region is |λ| ≤ 25 rad/s, damping ≥ 0.6, |Im λ| ≤ 20 rad/s.
double PaperDiskRadius(double omega_n, double zeta);

/// The constraint families, in the order they are relaxed when diagnosing infeasibility.
enum class LmiFamily { kRate, kDisk, kSector, kYBound, kPositivity, kObjective };
/// "rate (8)", "disk (9)", "sector (10)", "y-bound", "positivity (7)", "objective".
const char* ToString(LmiFamily family);

struct SynthesisOptions {
  double v_min = 0.0;
  double v_max = 5.0;
  int grid_intervals = 100;  ///< N: the uniform grid has N + 1 speeds
  double rho = 0.5;          ///< |v̇| ≤ ρ, m/s²
  double zeta = 0.6;
  double omega_n = 20.0;
  /// The disk radius imposed; nullopt: PaperDiskRadius(omega_n, zeta).
  std::optional<double> disk_radius;
  double actuator_limit = 1.5;  ///< recorded, and compared with the check's torque
  double margin = 1e-3;         ///< ε
  /// α in the rate family: L ± ρ·dY/dv + 2αY ⪯ −εI, a guaranteed decay rate of the
  /// Lyapunov function (all modes faster than e^(−αt) for any |v̇| ≤ ρ), 1/s.
  double decay_rate = 0.3;
  /// ε (issue 29): the schedule is read at the measured speed v̂ = r·v with |r − 1| ≤ ε (a
  /// wheel-radius error). The rate LMIs (8) at v̂_j then hold with Y_j, K̄_j for the bicycle
  /// at every true speed v̂_j/r, gridded at `speed_error_points` speeds over
  /// [v̂_j/(1+ε), v̂_j/(1−ε)], with ρ·(1+ε) for |dv̂/dt|: V = xᵀY(v̂)⁻¹x decays for every
  /// such r. The pole region (9), (10) is kept at the nominal speed only. 0: the paper's design.
  double speed_error = 0.0;
  int speed_error_points = 5;
  /// The model errors to be robust to (issue 29, model_box.h): the rate LMIs (8) at each grid
  /// point hold with the same Y_j, K̄_j for the model at every vertex of the box (and, with a
  /// speed error, at every vertex for each true speed), which makes them hold on the whole
  /// box, since A(v)·Y + B·K̄ is affine in each term's factor: V = xᵀY(v̂)⁻¹x then decays for
  /// every model in it. Like the speed error, the pole region (9), (10) and the segments'
  /// interior conditions stay on the nominal model. Empty: the paper's design.
  model::ModelBox model_box;
  double y_max = 0.0;  ///< 0: no y-bound block
  /// Impose (8) with the backward difference too at interior points (see the file comment).
  bool two_sided_rate = true;
  /// Impose (8)–(10) on the two interior Bernstein coefficients of every segment too (the
  /// end coefficients are the grid-point LMIs), so that they hold at every speed between
  /// the grid points and the segment proof (segment_proof.h) can show it.
  bool segment_conditions = true;
  /// μ: the objective is the speed-average of t_j + μ·tr(Ỹ_j). The trace term keeps the
  /// optimal set bounded (Y directions K does not see would otherwise be free), which the
  /// interior-point solvers need to converge.
  double trace_weight = 1.0;
  /// The LMIs are written for the scaled state x̃ = [φ, δ, φ̇/s, δ̇/s] (s in 1/s), so that
  /// "Y ⪰ I" and "Y ⪯ y_max·I" weigh angles and rates alike; the pole region, the rate
  /// condition and K are unchanged by the scaling (it is a similarity/congruence). The file
  /// stores Y, K̄ for the unscaled state: Y = T Ỹ T, K̄ = K̃̄ T, T = diag(1, 1, s, s).
  double state_scale = 10.0;
  /// With the default, a round the solver finds no solution for goes to kFallbackSdpSolver
  /// before anything is called infeasible (SDPA's failures are no proof: gains/README.md); a
  /// solver asked for by name is judged alone.
  std::string solver = kDefaultSdpSolver;
  std::string label = "schedule";
  /// Rounds of "check on the fine grid, halve the failing segments, solve again".
  int max_refinements = 3;
  CheckOptions check;
  bool verbose_solver = false;  ///< the solver's iteration log on stderr
  /// Called with one line of progress at each step (may be empty).
  std::function<void(const std::string&)> progress;
};

/// The SDP for one grid, with where each grid point's unknowns live.
struct LmiProblem {
  SdpProblem sdp;
  std::vector<double> speeds;
  double state_scale = 1.0;
  std::vector<int> y_first;     ///< first variable of Y_j (10: upper triangle, row by row)
  std::vector<int> kbar_first;  ///< first variable of K̄_j (4)
  std::vector<int> t_var;       ///< t_j
  std::vector<LmiFamily> block_family;  ///< per SDP block
};

/// Builds the SDP for `speeds` (strictly increasing, ≥ 2), leaving out the families in
/// `omit` (for the infeasibility diagnosis). Throws std::invalid_argument on bad options.
LmiProblem BuildLmiProblem(const model::LpvModel& model, const std::vector<double>& speeds,
                           const SynthesisOptions& options,
                           const std::vector<LmiFamily>& omit = {});

/// Y_j, K̄_j (for the unscaled state) from a solution x of `problem`.
void ExtractSolution(const LmiProblem& problem, const std::vector<double>& x,
                     std::vector<Matrix4>* y, std::vector<RowVector4>* kbar);

/// Thrown when the LMIs have no solution. what() says which family fails and what to relax.
class InfeasibleDesign : public std::runtime_error {
 public:
  InfeasibleDesign(const std::string& what, std::vector<LmiFamily> culprits)
      : std::runtime_error(what), culprits_(std::move(culprits)) {}
  /// Families whose removal alone makes the problem feasible (empty: none alone does).
  const std::vector<LmiFamily>& culprits() const { return culprits_; }

 private:
  std::vector<LmiFamily> culprits_;
};

/// Thrown when the solver fails and no single relaxed family makes the problem solvable, so
/// infeasibility is not proven (what() has the same diagnosis as InfeasibleDesign's).
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One round of the design: what was solved and how long each step took.
struct SolveRecord {
  int grid_points = 0;
  int unknowns = 0;
  int blocks = 0;
  std::string solver;
  SdpSolution solution;  ///< x left empty; solution.setup and .iterate are the solve's steps
  StepTime build;    ///< the LMIs as an SdpProblem
  StepTime verify;   ///< every block's λ_min at the returned x
  StepTime extract;  ///< Y, K̄ and K = K̄·Y⁻¹ per grid point
  StepTime check;    ///< the closed-loop check on the fine grid
  double worst_block_violation = 0.0;  ///< max over blocks of −λ_min(F(x)) (≤ 0: all hold)
};

struct SynthesisResult {
  GainSchedule schedule;        ///< schedule_id set, certified_range from `check`
  CheckReport check;            ///< of the final schedule, on schedule.model
  std::vector<SolveRecord> solves;
};

/// Designs a schedule: uniform grid, solve, check on the fine grid, halve the segments that
/// fail and solve again (up to max_refinements rounds). Throws InfeasibleDesign (naming the
/// failing family), SolverFailure, or std::invalid_argument for bad options. A schedule is
/// returned even if the final check still fails somewhere; its certified_range then covers
/// only the passing part and `check` says where it fails.
SynthesisResult Synthesize(const model::LpvModel& model, const SynthesisOptions& options);

}  // namespace riderless::gains
