#pragma once

/// @file
/// The delay margin of a gain schedule (issue 26, item 3): how much constant command delay
/// the sampled loop u_k = sat(K(v)·x_k) tolerates at each speed, and how many consecutive lost
/// commands it recovers from. Computed exactly on the discrete model, not estimated from the
/// continuous loop: the controller samples every T = 10 ms, and a delay τ = d·T + τ_f
/// (d whole periods, 0 ≤ τ_f < T) makes each period see the previous command for τ_f and
/// the new one for T − τ_f:
///
///   x_{k+1} = Φ x_k + Γ₀ u_{k−d} + Γ₁ u_{k−d−1},   Φ = e^{AT},
///   Γ₀ = ∫₀^{T−τ_f} e^{As} ds B,   Γ₁ = e^{A(T−τ_f)} ∫₀^{τ_f} e^{As} ds B.
///
/// With the held inputs u_{k−1} … u_{k−d−1} in the state the loop is one matrix of size
/// 4 + d + 1; it is stable when its spectral radius is < 1. Off the real-time path (it
/// allocates): riderless-gains check and the tests call it.

#include <optional>
#include <string>
#include <vector>

#include "riderless/gains/gain_schedule.h"
#include "riderless/model/lpv_model.h"

namespace riderless::gains {

struct DelayMarginOptions {
  /// The controller's sampling period T, s (the paper's 10 ms).
  double period_s = 0.01;
  /// The delay is scanned from 0 in these steps for the first loss of stability, then
  /// bisected to `resolution_s`. A window of instability narrower than a step can be missed.
  double scan_step_s = 1e-3;
  double resolution_s = 1e-4;
  /// Beyond this the margin is reported as "more than the cap" (std::nullopt).
  double max_delay_s = 1.0;
  /// Lost commands: the initial roll of x0 = [φ0, 0, 0, 0] (the check's φ0), the roll that
  /// counts as fallen, how far |x| must decay (a fraction of |x0|) and how fast.
  double phi0_deg = -2.25;
  double fall_roll_deg = 30.0;
  double recovered_fraction = 1e-3;
  double recovery_time_s = 30.0;
  /// Runs of lost commands are tried from 0 up to this; beyond it std::nullopt.
  int max_lost_periods = 200;
  /// ScheduleDelayMargin: at most this many of the certified grid speeds, evenly spread with
  /// both ends (0: every one). A service judging by the margin at start-up takes a few (it
  /// interpolates between them) so that it starts in milliseconds, not most of a second.
  std::size_t max_speeds = 0;
};

/// One period of the loop with the command acting `tau_f` (0 ≤ τ_f < T) into the period.
struct DelayedDiscretization {
  Matrix4 Phi = Matrix4::Zero();
  Vector4 Gamma0 = Vector4::Zero();  ///< weight of the command that arrives in this period
  Vector4 Gamma1 = Vector4::Zero();  ///< weight of the one still held until τ_f
};

/// Exact discretisation of ẋ = A x + B u over `period_s` with the input switching at `tau_f`
/// (augmented-matrix exponentials). Throws std::invalid_argument unless 0 ≤ τ_f < T.
DelayedDiscretization DiscretizeDelayed(const Matrix4& a, const Vector4& b, double period_s,
                                        double tau_f);

/// The closed loop with u_k = K x_k acting `tau_s` after sample k (no saturation): the
/// matrix of the state [x_k, u_{k−1}, …, u_{k−d−1}], size 4 + d + 1.
Eigen::MatrixXd DelayedClosedLoop(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  double period_s, double tau_s);

/// The spectral radius of DelayedClosedLoop: < 1 is stable.
double DelayedSpectralRadius(const Matrix4& a, const Vector4& b, const RowVector4& k,
                             double period_s, double tau_s);

/// The same for a design that feeds back its own commands in flight (held_input_design.h):
/// u_k = K x_k + Σ held[i−1] u_{k−i}; the state has max(d + 1, held.size()) held inputs.
/// The held gains act on the last commands whatever the actual delay is.
Eigen::MatrixXd DelayedClosedLoop(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const std::vector<double>& held, double period_s, double tau_s);
double DelayedSpectralRadius(const Matrix4& a, const Vector4& b, const RowVector4& k,
                             const std::vector<double>& held, double period_s, double tau_s);

/// The largest constant delay, s, such that every delay from 0 up to it keeps the loop
/// stable (the first loss from 0: the loop may regain stability at larger delays, which does
/// not count), to options.resolution_s below the boundary. 0 if the undelayed loop is
/// unstable; std::nullopt if stable up to options.max_delay_s.
std::optional<double> DelayMargin(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const DelayMarginOptions& options = {});
/// With held gains (as DelayedClosedLoop above).
std::optional<double> DelayMargin(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const std::vector<double>& held,
                                  const DelayMarginOptions& options);

/// The longest run N of lost commands the saturated sampled loop recovers from, starting at
/// x0 = [φ0, 0, 0, 0] with no torque applied yet: the first N commands are lost, so the
/// actuator holds its last value — 0 — for N periods, then u_k = sat(K x_k) (|u| ≤
/// `actuator_limit`, undelayed). Recovered: |φ| < fall_roll_deg at every sample and |x| below
/// recovered_fraction·|x0| within recovery_time_s. Every run from 0 to N recovers (the first
/// failure minus one); −1 if even the undisturbed loop does not; std::nullopt if every run up
/// to options.max_lost_periods does.
std::optional<int> LostPeriods(const Matrix4& a, const Vector4& b, const RowVector4& k,
                               double actuator_limit, const DelayMarginOptions& options = {});
/// With held gains: the controller's own last commands are the ones it sent, lost or not.
std::optional<int> LostPeriods(const Matrix4& a, const Vector4& b, const RowVector4& k,
                               const std::vector<double>& held, double actuator_limit,
                               const DelayMarginOptions& options);

/// Both figures at one speed.
struct DelayMarginAt {
  double v = 0.0;                   ///< m/s
  std::optional<double> delay_ms;   ///< DelayMargin in ms; nullopt: beyond the cap
  std::optional<int> lost_periods;  ///< LostPeriods; nullopt: beyond the cap
};

/// The figures at every grid speed of `schedule` inside its certified range, with K from
/// the schedule's evaluator (as the controller computes it) on `model`, and the schedule's
/// actuator limit. Throws std::invalid_argument for options out of range.
std::vector<DelayMarginAt> ScheduleDelayMargin(const GainSchedule& schedule,
                                               const model::LpvModel& model,
                                               const DelayMarginOptions& options = {});

/// The delay margin at speed `v`, ms: linear between the grid speeds of `margins` (sorted by
/// speed), the edge's outside them; nullopt if `margins` is empty or a neighbour's margin is
/// beyond the cap.
std::optional<double> DelayMarginAtSpeed(const std::vector<DelayMarginAt>& margins, double v);

/// The least margin over the speeds a run goes through (ms) and the speed where it is;
/// nullopt when no margin is known at any of them.
struct LeastMargin {
  double delay_ms = 0;
  double v = 0;
};
std::optional<LeastMargin> LeastDelayMargin(const std::vector<DelayMarginAt>& margins,
                                            const std::vector<double>& speeds);

/// For people: a headline (the least margin and the fewest lost commands, and where) and a
/// table of at most `max_rows` of the speeds, evenly spread and always with the first and the
/// last; lines indented by two spaces, ending with a newline. "" if `margins` is empty.
std::string FormatDelayMargin(const std::vector<DelayMarginAt>& margins,
                              const DelayMarginOptions& options, int max_rows = 11);

/// Throws std::invalid_argument naming the first option out of range.
void ValidateDelayMarginOptions(const DelayMarginOptions& options);

}  // namespace riderless::gains
