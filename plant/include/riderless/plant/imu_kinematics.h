#pragma once

/// @file
/// What an accelerometer on the bicycle's rear frame reads: the model both the simulated
/// sensors (the truth) and the estimator (its inverse) use. Derivation (docs/sensors.md):
///
/// Axes as the benchmark's (x forward, y right, z down; φ > 0 leans right, δ > 0 steers
/// right, yaw ψ > 0 turns right). The rear contact rolls without side slip at speed v along
/// the heading, so the rear frame yaws at (Meijaard et al. 2007, the kinematic relation)
///     ψ̇ = (v·δ + c·δ̇)·cos λ / w            (w wheelbase, c trail, λ steer-axis tilt).
/// A point P fixed to the rear frame, `ahead` (x_a) in front of the rear contact and
/// `height` (h) above the ground when upright, is at R + x_a·e_x(ψ) + h·sin φ·e_y(ψ) −
/// h·cos φ·e_z. Differentiating twice, to first order in the small quantities φ, δ, ψ̇ and
/// their rates, its horizontal acceleration across the heading is
///     a_y = v·ψ̇ + x_a·ψ̈ + h·φ̈,    ψ̈ = (v̇·δ + v·δ̇ + c·δ̈)·cos λ / w
/// (centripetal, the yaw acceleration's tangential part, the roll acceleration's). An
/// accelerometer measures specific force f = a − g⃗ (at rest it reads g upwards). Its
/// lateral axis rolls with the frame, y_b = cos φ·e_y + sin φ·e_z, so it reads
///     f_lat = a_y·cos φ − g·sin φ,
/// and the frame's "up" axis reads f_up = a_y·sin φ + g·cos φ. In a balanced steady turn
/// a_y ≈ g·tan φ and f_lat ≈ 0: the accelerometer alone cannot tell lean from turning,
/// which is why the estimator subtracts a_y computed from v and the steer, and why the gyro
/// carries the fast part. Neglected: second-order terms (h·φ̇²·sin φ, x_a·ψ̇² along x,
/// 2·h·φ̇·ψ̇ …: below 1 % of the retained terms at |φ|, |δ| ≤ 5°), tyre side slip, a
/// sloping road (the roll is then relative to the local vertical, which is also what the
/// bicycle balances about).

namespace riderless::plant {

/// Where the accelerometer sits and the bicycle geometry its reading depends on.
struct ImuMount {
  /// Wheelbase w, trail c and steer-axis tilt λ: the paper does not give its prototype's
  /// geometry; the benchmark bicycle's (a city bicycle's proportions) are assumed.
  double wheelbase = 1.02;                   ///< m
  double trail = 0.08;                       ///< m
  double steer_axis_tilt = 0.3141592653589793;  ///< rad (π/10, 18°)
  /// The paper's gyro sits on the top tube next to the steering servo (its Fig. 6); the
  /// accelerometer is taken to share its board: 0.8 m up, 0.7 m ahead of the rear contact.
  double height = 0.8;                       ///< m above the ground when upright
  double ahead = 0.7;                        ///< m ahead of the rear contact
  double gravity = 9.81;                     ///< m/s²
};

/// The rear frame's motion at one instant (rad, rad/s, rad/s², m/s, m/s²).
struct FrameMotion {
  double phi = 0, phi_ddot = 0;
  double delta = 0, delta_dot = 0, delta_ddot = 0;
  double v = 0, v_dot = 0;
};

/// ψ̇ = (v·δ + c·δ̇)·cos λ / w, rad/s.
double YawRate(const ImuMount& m, double v, double delta, double delta_dot);

/// a_y = v·ψ̇ + x_a·ψ̈ without the roll term h·φ̈: the part known from the speed and the steer.
double SteerLateralAcceleration(const ImuMount& m, const FrameMotion& s);

/// a_y = v·ψ̇ + x_a·ψ̈ + h·φ̈: the mount point's horizontal acceleration across the heading.
double LateralAcceleration(const ImuMount& m, const FrameMotion& s);

/// f_lat = a_y·cos φ − g·sin φ: what an ideal accelerometer along the frame's lateral axis reads.
double LateralSpecificForce(const ImuMount& m, const FrameMotion& s);

/// f_up = a_y·sin φ + g·cos φ: along the frame's up axis (what a mounting tilt mixes in).
double UpSpecificForce(const ImuMount& m, const FrameMotion& s);

/// The roll φ for which a_y·cos φ − g·sin φ = f_lat (|φ| < π/2): the exact inverse,
/// φ = atan2(a_y, g) − asin(f_lat / √(a_y² + g²)), the argument clamped to [−1, 1].
double RollFromLateralSpecificForce(const ImuMount& m, double f_lat, double a_y);

}  // namespace riderless::plant
