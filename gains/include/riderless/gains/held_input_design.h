#pragma once

/// @file
/// A gain schedule designed for a command delay (issue 26, item 5): `riderless-synth
/// --delay-ms D`. The controller's command u_k = K x_k acts τ after its sample (the round trip
/// of the link, delay_margin.h), so the plant sees the commands still in flight; the
/// controller knows them (it sent them), and a design that feeds them back,
///
///   u_k = K_x(v) x_k + Σ_{i=1}^{h} k_i(v) u_{k−i},
///
/// acts on the whole state of the delayed loop z_k = [x_k, u_{k−1}, …, u_{k−h}] (the state of
/// delay_margin.h's DelayedClosedLoop, padded to h held inputs). A static K(v)·x cannot: near
/// its optimum the shipped schedule loses the bicycle at ~100 ms at 0.5 m/s whatever it is
/// scaled by (docs/latency.md). h = the design's longest delay in whole periods + 1.
///
/// The LMIs, at every design speed v_j and every delay τ_i of the grid over [0, D]:
///
///   [[c·Z(v⁺),  F(τ_i) Z_j + G(τ_i) W_j], [·ᵀ,  Z_j]] ⪰ ε I,    c = e^{−2αT},
///
/// with the gain K_aug,j = W_j Z_j⁻¹ and v⁺ = v_j ± ρT the speed a period later (Z linear
/// between the design speeds). One Z_j for every τ_i: V = zᵀZ⁻¹z decays whichever of the grid's
/// delays each period sees, so the design holds for a delay that jitters over [0, D], not
/// only for each constant one. The scale: Z_j ⪰ diag(x̄², ū²) over the states a run starts
/// from (x̄: the paper's initial roll and a margin on the rates, ū: the actuator limit), and
/// the torque over that ellipsoid is bounded: W_j Z_j⁻¹ W_jᵀ ≤ t_j, minimised (the sum of
/// the t_j), so the gains are no larger than the delay interval needs. Feasibility, not the
/// bound, is what the design promises; the check (schedule_check.h) and the delay margin
/// (delay_margin.h) judge the result on the sampled loop at every grid speed.

#include <string>
#include <vector>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/gains/sdp_solver.h"
#include "riderless/model/lpv_model.h"

namespace riderless::gains {

struct HeldInputDesignOptions {
  double period_s = 0.01;          ///< the controller's T
  double delay_s = 0.1;            ///< D: the design holds for every delay in [0, D], s
  double delay_step_s = 0.005;     ///< the grid over [0, D] (and D itself)
  double rho = 0.5;                ///< |v̇| ≤ ρ, m/s²
  double decay_rate = 0.0;         ///< α, 1/s
  double margin = 1e-6;            ///< ε
  double state_scale = 10.0;       ///< s of the scaled state [φ, δ, φ̇/s, δ̇/s]
  double actuator_limit = 1.5;     ///< ū, N·m
  Vector4 initial_state_scale{0.04, 0.04, 0.04, 0.04};  ///< x̄ (scaled state)
  std::string solver = kDefaultSdpSolver;
};

/// The gains at one design speed: u = k·x + Σ held[i−1]·u_{k−i}.
struct HeldInputGains {
  double v = 0.0;
  RowVector4 k = RowVector4::Zero();
  std::vector<double> held;
};

struct HeldInputDesign {
  std::vector<HeldInputGains> gains;  ///< one per design speed, increasing
  SdpSolution solution;               ///< of the solve (x cleared)
  double worst_block_violation = 0.0; ///< −λ_min over every block at the solution
};

/// The number of held inputs of a design for `delay_s` with period `period_s`.
int HeldInputCount(double delay_s, double period_s);

/// Solves the LMIs above at `speeds` (increasing, at least 2). Throws std::invalid_argument
/// for options out of range, and InfeasibleDesign-like std::runtime_error "…: infeasible …;
/// try a shorter --delay-ms or a narrower speed range" when the solver finds no solution.
HeldInputDesign DesignHeldInputFeedback(const model::LpvModel& model,
                                        const std::vector<double>& speeds,
                                        const HeldInputDesignOptions& options);

/// A schedule file of the design: "linear-K" at the design speeds, K and "held_gains" per
/// speed, design.delay_ms = D; Y is the identity and K̄ = K (the design's Lyapunov matrix is
/// (4 + h)-square and has no place in the file; nothing reads Y of a linear-K schedule but the
/// paper's rate check, which a design for a delay does not claim). The certified range is
/// what CheckSchedule (the sampled loop at every delay in [0, D]) passes; `check` gets its
/// report.
GainSchedule HeldInputSchedule(const model::LpvModel& model, const HeldInputDesign& design,
                               const HeldInputDesignOptions& options, const std::string& label,
                               CheckReport* check);

}  // namespace riderless::gains
