#pragma once

/// @file
/// The closed-loop check of a gain schedule: A(v) + B·K(v) on a grid at least ten times
/// finer than the design grid, with K(v) from the same GainScheduleEvaluator the controller
/// uses, and the proof that the design conditions hold between those samples, on every
/// segment (segment_proof.h). riderless-gains check, riderless-synth (to refine the grid) and
/// the controller (before accepting a new schedule) all call CheckSchedule. Not for the
/// real-time path.

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/segment_proof.h"
#include "riderless/model/lpv_model.h"

namespace riderless::gains {

struct CheckOptions {
  /// Fine points per design-grid interval (≥ 10: the issue asks for a grid ten times finer).
  int points_per_interval = 10;
  /// Initial roll for the torque figures, degrees (the paper's experiment: −2.25°).
  double phi0_deg = -2.25;
  /// Length of each frozen-speed simulation, s.
  double sim_duration_s = 10.0;
  /// Simulation step (RK4), s.
  double sim_step_s = 1e-3;
  /// A closed-loop pole counts as inside the design region when its damping is at least
  /// ζ − damping_tolerance and its modulus at most disk_radius·(1 + radius_tolerance).
  double damping_tolerance = 1e-6;
  double radius_tolerance = 1e-6;
  /// A mode is reported as losing steering control where the scaled PBH measure of an
  /// unstable open-loop mode (model::ModeControllability::pbh) falls below this.
  double pbh_threshold = 1e-3;
  /// Prove the design conditions on every segment (segment_proof.h). Off: the sampled
  /// check alone, as before issue 30 (for comparisons; nothing that accepts a schedule
  /// turns it off).
  bool prove = true;
  ProofOptions proof;
  /// Also compute the delay margin at the grid speeds inside the certified range
  /// (delay_margin.h; its φ0 is phi0_deg above). It costs about a second for a 101-point
  /// schedule, so it is off here: riderless-gains check turns it on; the controller and the
  /// synthesis's refinement rounds, which run the check for their verdict, do not need it.
  bool delay_margin = false;
  DelayMarginOptions delay_margin_options;
};

/// The closed loop at one fine speed.
struct SpeedSample {
  double v = 0.0;
  RowVector4 K = RowVector4::Zero();
  double min_damping = 0.0;      ///< min over poles of −Re λ/|λ|
  double max_abs_lambda = 0.0;   ///< rad/s
  double max_real_part = 0.0;    ///< 1/s
  /// max eigenvalue of Y^(−1/2)·(A Y + B K̄ + (·)ᵀ ± ρ·dY/dv)·Y^(−1/2) over both signs (and,
  /// at a grid point, the slopes of both adjacent segments), with the interpolated Y(v),
  /// K̄(v); 1/s. < 0: (8) holds, and −½ of it is the decay rate of xᵀY⁻¹x it guarantees.
  double rate_max_eig = 0.0;
  double worst_unstable_pbh = 0.0;  ///< open-loop controllability of the unstable modes
  double initial_torque = 0.0;      ///< |K(v)·x0|, N·m
  /// A design for a delay (held gains): the largest spectral radius of the sampled loop
  /// (delay_margin.h) over the delays 0, 1 ms, …, design.delay_ms; < 1 is its region, and
  /// in_region says so. 0 for a plain schedule.
  double delayed_radius = 0.0;
  bool in_region = false;           ///< poles inside the disk ∩ sector
  bool rate_ok = false;             ///< the rate condition (8) holds here
  /// The segment holding v is proved (at a grid point: one of the two); true when the
  /// check runs without the proof.
  bool proved = true;
  bool passed() const { return in_region && rate_ok; }
};

/// A closed interval of speeds, m/s.
using SpeedRange = std::pair<double, double>;

struct CheckReport {
  /// The whole grid range is inside the design region and the rate condition holds at
  /// every fine speed, and (unless CheckOptions::prove is off) every segment is proved.
  bool passed = false;
  double zeta = 0.0, disk_radius = 0.0, rho = 0.0;  ///< what was checked against

  double worst_damping = 0.0, worst_damping_v = 0.0;
  double max_abs_lambda = 0.0, max_abs_lambda_v = 0.0;
  double max_real_part = 0.0, max_real_part_v = 0.0;
  double max_rate_eig = 0.0, max_rate_eig_v = 0.0;
  bool rate_ok = false;

  /// Fine speeds where the check fails, merged into ranges (empty when passed).
  std::vector<SpeedRange> failing;
  /// Design-grid segments (index j: [v_j, v_j+1]) that contain a failing fine speed, or
  /// whose proof failed.
  std::vector<int> failing_segments;
  /// The longest run of passing fine speeds whose segments are proved: what the schedule
  /// may claim as certified. {NaN, NaN} if there is none.
  SpeedRange certified{0.0, 0.0};
  /// The proof between the grid points (empty segments when CheckOptions::prove is off),
  /// and the segments it could not prove, merged into speed ranges.
  ProofReport proof;
  std::vector<SpeedRange> unproved;

  /// Torque for x0 = [φ0, 0, 0, 0]:
  double phi0_deg = 0.0;
  double initial_torque = 0.0, initial_torque_v = 0.0;  ///< max over v of |K(v)·x0|
  double simulated_peak_torque = 0.0, simulated_peak_v = 0.0;  ///< max |u(t)| over frozen-speed runs
  /// Guaranteed for any speed history with |v̇| ≤ ρ (valid where the rate condition holds):
  /// |u(t)| ≤ sqrt(max_v x0ᵀY(v)⁻¹x0 · max_v K(v)Y(v)K(v)ᵀ).
  double lyapunov_torque_bound = 0.0;
  double actuator_limit = 0.0;
  /// Speeds where |K(v)·x0| ≤ actuator_limit (reported, not part of `passed`).
  std::vector<SpeedRange> torque_within_limit;

  /// Open-loop controllability of (A(v), B): the smallest PBH measure of an unstable mode
  /// and where, and the speed ranges where it is below CheckOptions::pbh_threshold.
  double min_unstable_pbh = 0.0, min_unstable_pbh_v = 0.0;
  std::vector<SpeedRange> weak_control;

  std::vector<SpeedSample> samples;

  /// With CheckOptions::delay_margin: per grid speed in the schedule's certified range, the
  /// largest constant command delay the sampled loop stays stable with and the longest run of
  /// lost commands it recovers from (empty otherwise), and the options (caps) they used.
  std::vector<DelayMarginAt> delay_margin;
  DelayMarginOptions delay_margin_options;
  /// A design for a delay (issue 26): judged by the sampled loop with its held gains at every
  /// delay in [0, design_delay_ms], not by the continuous region, and not proved between
  /// samples (the proof is of the paper's LMIs). 0: a plain schedule.
  double design_delay_ms = 0.0;
  double max_delayed_radius = 0.0, max_delayed_radius_v = 0.0;
};

/// Checks `schedule` against the design region it records (design.zeta, design.disk_radius,
/// design.rho) on `model` (normally the schedule's own; pass another bicycle to see how the
/// gains do on it). Throws std::invalid_argument for options out of range.
CheckReport CheckSchedule(const GainSchedule& schedule, const model::LpvModel& model,
                          const CheckOptions& options = {});

/// A human-readable summary (several lines, ends with a newline). With `per_speed`, also a
/// table of the failing fine speeds.
std::string FormatCheckReport(const CheckReport& report, bool per_speed = false);

/// "[a, b], [c, d]" (m/s, 3 decimals); "none" if empty.
std::string FormatRanges(const std::vector<SpeedRange>& ranges);

}  // namespace riderless::gains
