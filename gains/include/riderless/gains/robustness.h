#pragma once

/// @file
/// How much a schedule's closed loop tolerates, per speed (issue 29): what a first outdoor
/// run needs to know beyond "the LMIs hold on the grid". Every figure is for the loop that
/// runs: the bicycle frozen at speed v, sampled with a zero-order hold at the controller's
/// period, u_k = sat(K(v̂)·x_k) with K from the same GainScheduleEvaluator the controller
/// uses (so a speed outside the certified range is clamped as there). Frozen speed: none of
/// them says anything about how fast v may change (the rate condition (8) does). What each
/// number means (gains/README.md, "Robustness"):
///  * speed error: K evaluated at the measured speed v̂ = r·v; [r_min, r_max] the interval of
///    r around 1 for which the sampled loop is stable (spectral radius < 1), found by a scan
///    in steps of 0.5 % refined by bisection to 1e-4; `tolerated` = min(1 − r_min, r_max − 1);
///    the same for the continuous loop A(v) + B·K(r·v) beside it;
///  * gain margin: the interval of a scalar k on the torque (u = k·K·x) that keeps it stable;
///  * disk margin (Seiler, Packard, Gahinet 2020, balanced σ = 0): the largest α such that the
///    loop stays stable for every simultaneous gain and phase change f = (1 + δ/2)/(1 − δ/2),
///    |δ| < α, at the plant input; α = 1/max_ω |(1 − L)/(2(1 + L))| over a frequency grid,
///    L(z) = −K(zI − A_d)⁻¹B_d; the gain interval [(2 − α)/(2 + α), (2 + α)/(2 − α)] and
///    phase margin ±2·atan(α/2) it guarantees together;
///  * recoverable roll under the actuator limit: a bound — the largest φ0 with
///    [φ0, 0, 0, 0] inside an ellipsoid xᵀPx ≤ c that the saturated loop provably never
///    leaves and in which it converges (P from an SDP: the sector sat(u) = λu, λ ∈ [θ, 1],
///    holds in the ellipsoid, the Lyapunov decrease holds at both ends of [θ, 1], θ scanned;
///    the result is verified with P's own eigenvalues, not taken from the solver) — and the
///    largest φ0 the simulated saturated loop recovers from (scan of 0.25°, bisection to
///    0.01°; recovered: |φ| below 30° throughout and |x| below 1e-3 of its start after 30 s).
///    The bound is at most the simulation (a check of both);
///  * model terms (model_box.h): for each of gravity, damping, stiffness and input alone, the
///    interval of its factor for which the sampled loop on the scaled model stays stable, K as
///    for the nominal one (input is the gain margin again, seen from the plant's side);
///  * outside the certified range (report-wide): the controller holds the gains of the range's
///    edge there (GainScheduleEvaluator clamps the speed); how far below v_min and above v_max
///    the sampled loop with those gains is still stable, scanned in steps of 0.005 m/s and
///    refined by bisection (below: down to 0; above: up to 3·v_max).
/// Not for the real-time path.

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>


#include "riderless/gains/gain_schedule.h"
#include "riderless/model/lpv_model.h"
#include "riderless/model/model_box.h"

namespace riderless::gains {

struct RobustnessOptions {
  /// The speeds to report (m/s); those outside the schedule's certified range are skipped.
  std::vector<double> speeds{0.2, 0.5, 1.0, 1.6, 2.1, 3.0, 4.0, 5.0};
  double period_s = 0.01;        ///< the controller's period
  double actuator_limit = 0.0;   ///< N·m; 0: the schedule's design.actuator_limit
  double fall_angle_deg = 30.0;  ///< a simulated roll beyond this has fallen
  double sim_duration_s = 30.0;
  std::string solver = "sdpa";   ///< for the ellipsoid's SDP
  /// The θ of the sector condition tried for the ellipsoid (each gives a valid bound).
  std::vector<double> thetas{1.0, 0.8, 0.6, 0.5, 0.4, 0.3, 0.25, 0.2, 0.15, 0.1, 0.07, 0.05};
};

/// A closed interval [lo, hi] of a factor; `hi` may be +∞ (reported as null).
struct FactorRange {
  double lo = 0, hi = 0;
};

struct SpeedRobustness {
  double v = 0;
  bool stable = false;           ///< the nominal sampled loop (r = 1, k = 1)
  double spectral_radius = 0;    ///< of the nominal sampled loop
  FactorRange speed_scale;       ///< r: K(r·v) on the bicycle at v, sampled
  FactorRange speed_scale_continuous;
  double tolerated_speed_error = 0;  ///< min(1 − r_min, r_max − 1)
  FactorRange gain;              ///< k: u = k·K·x
  double disk_alpha = 0;         ///< the balanced disk margin α
  double disk_frequency = 0;     ///< rad/s where it is attained
  FactorRange disk_gain;         ///< what α guarantees for the gain
  double disk_phase_deg = 0;     ///< and for the phase, ± degrees
  double roll_bound_deg = 0;     ///< recoverable initial roll, the invariant-ellipsoid bound
  double roll_bound_theta = 0;   ///< the θ that gave it
  double roll_simulated_deg = 0; ///< recoverable initial roll, simulated
  /// Per model::ModelTerm: the factor on that term alone that keeps the sampled loop stable.
  std::array<FactorRange, model::kModelTerms> model_terms{};
  /// A constant error e in the roll the controller is given (an estimator's offset, a
  /// mis-levelled roll reference): the loop settles where A·x + B·K·(x + e·[1,0,0,0]) = 0, a
  /// steady turn. Per degree of e: the true lean and steer there (deg) and the torque that
  /// holds it (N·m); `offset_held_deg` = actuator limit / |torque per degree|, the largest
  /// offset the actuator can hold at all (beyond it the torque saturates and the bicycle falls).
  double offset_lean_per_deg = 0, offset_steer_per_deg = 0, offset_torque_per_deg = 0;
  double offset_held_deg = 0;
};

/// The loop beyond one edge of the certified range, with the edge's gains.
struct ClampedSpeeds {
  double edge = 0;       ///< v_min or v_max of the certified range, m/s
  double stable_to = 0;  ///< the farthest speed from the edge with every speed between stable
                         ///< (NaN: not stable even at the edge)
  double scanned_to = 0; ///< how far the scan went (stable_to == scanned_to: stable throughout)
};

struct RobustnessReport {
  double period_s = 0, actuator_limit = 0;
  std::vector<SpeedRobustness> speeds;
  ClampedSpeeds below, above;
};

/// The figures for `schedule` on `bicycle` (normally the schedule's own model). Throws
/// std::invalid_argument for options out of range.
RobustnessReport ComputeRobustness(const GainSchedule& schedule, const model::LpvModel& bicycle,
                                   const RobustnessOptions& options = {});

/// How far beyond `edge` (towards `limit`) the sampled loop with the clamped gains stays stable.
ClampedSpeeds ClampedStability(const GainSchedule& schedule, const model::LpvModel& bicycle,
                               double edge, double limit, double period_s);

/// One speed's figures (what ComputeRobustness does per speed).
SpeedRobustness RobustnessAt(const GainSchedule& schedule, const model::LpvModel& bicycle,
                             double v, const RobustnessOptions& options);

/// {"period_s", "actuator_limit_Nm", "loop", "speeds": [{"v", "stable", "spectral_radius",
///  "speed_error": {"r_min", "r_max", "tolerated", "continuous": {"r_min", "r_max"}},
///  "gain_margin": {"lower", "upper", "lower_db", "upper_db"},
///  "disk_margin": {"alpha", "frequency_rad_s", "gain": [lo, hi], "phase_deg"},
///  "recoverable_roll_deg": {"bound", "bound_theta", "simulated"},
///  "model_terms": {"gravity": {"lo", "hi"}, "damping", "stiffness", "input"},
///  "roll_offset": {"lean_per_deg", "steer_per_deg", "torque_Nm_per_deg", "held_deg"}}],
///  "outside_range": {"below": {"edge", "stable_down_to", "scanned_to"},
///                    "above": {"edge", "stable_up_to", "scanned_to"}}}; +∞ as null.
nlohmann::ordered_json RobustnessToJson(const RobustnessReport& report);

/// A table, one line per speed (ends with a newline).
std::string FormatRobustness(const RobustnessReport& report);

}  // namespace riderless::gains
