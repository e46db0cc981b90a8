#pragma once

/// @file
/// The state x = [φ, δ, φ̇, δ̇] from a real bicycle's sensors: one estimator for the
/// hardware gateway (board_estimator.h, from a board's raw frames) and the simulator's
/// sensor chain (sensors.h). docs/sensors.md has the model, the tuning and what it does
/// about the gyro's bias; in short:
///
/// **Roll**: a Kalman filter on x_r = [φ, ω, α, b] (roll, roll rate, roll acceleration,
/// gyro bias) with a kinematic process model (white roll jerk, the bias a random walk: no
/// bicycle model, so no model error enters here) and two measurements,
///   gyro   y_g = ω + b + n_g,
///   accel  y_a = (a_s + h·α)·cos φ − g·sin φ + o + n_a   (imu_kinematics.h),
/// a_s = v·ψ̇ + x_a·ψ̈ the lateral acceleration from the measured speed and the steer
/// observer's δ, δ̇, δ̈, o the accelerometer's offset (zero-g offset and mounting tilt),
/// calibrated against the pendulum while the bicycle is held still (the paper's initial
/// roll); the accelerometer update is an extended-Kalman step about the estimate. [φ, b] is
/// observable from y_a and y_g, so the filter's error is stable and a constant bias leaves
/// no roll error at all in steady state (the bias is a state: zero DC gain from it to φ̂ −
/// φ); a bias drifting at β rad/s² leaves about β / k_b (k_b the steady bias gain). What the
/// accelerometer cannot separate from the roll — its offset after calibration, a wrong speed
/// in a turn, the geometry — passes into φ̂ with gain one at low frequency.
/// Without an accelerometer (NaN readings: a version-1 board) it integrates the gyro less
/// the bias found at standstill, which then stays as it was: the drift is back.
///
/// **Steer rate**: a Kalman tracker on [δ, δ̇, δ̈] (white jerk) from the quantized steer
/// reading, instead of a filtered difference.
///
/// **Speed**: passed through as measured (the encoder's error is stated in docs/sensors.md:
/// a wheel-radius error scales it and no sensor here can see that).
///
/// Variable sample intervals (lost frames) are propagated exactly. Real-time safe: no
/// allocation, fixed-size matrices, bounded time.

#include <cstdint>
#include <limits>
#include <numbers>

#include <Eigen/Core>

#include "riderless/plant/imu_kinematics.h"

namespace riderless::plant {

struct StateEstimatorConfig {
  /// kKalman: as above. kIntegrate: the paper's prototype chain — the gyro less the
  /// standstill bias (0 without a standstill) integrated (trapezoid) from the start roll,
  /// the steer rate by first-order filtered differentiation (τ = steer_rate_filter_tau).
  enum class Mode { kKalman, kIntegrate } mode = Mode::kKalman;
  ImuMount mount;        ///< where the estimator takes the accelerometer (and geometry) to be
  double period = 0.01;  ///< s: the nominal sample interval the noise figures below refer to

  // Roll filter tuning (docs/sensors.md, "Tuning").
  double gyro_noise = 0.2 * std::numbers::pi / 180;        ///< rad/s per sample at `period`
  double gyro_bias_walk = 0.3 * std::numbers::pi / 180;    ///< rad/s/√s (tuned: docs/sensors.md)
  double roll_jerk = 1000.0;     ///< (rad/s³)²·s, white-jerk density of the roll kinematics
  double accel_noise = 0.1;      ///< m/s² per sample: part and the model's neglected terms
  double accel_vibration = 0.05; ///< m/s² per (m/s) of speed: the vibration, added in quadrature
  double accel_gate = 5.0;       ///< an innovation beyond this many σ is skipped (0: never) ...
  int accel_gate_limit = 200;    ///< ... unless that many in a row were (then it is believed)
  double initial_bias_sigma = 0.5 * std::numbers::pi / 180;  ///< rad/s, without a standstill
  double initial_roll_sigma = 2.0 * std::numbers::pi / 180;  ///< rad, without a standstill
  double pendulum_sigma = 0.1 * std::numbers::pi / 180;      ///< rad, the standstill roll reference

  // Steer tracker tuning.
  double steer_noise = 0.05 * std::numbers::pi / 180;  ///< rad per sample (ADC step 0.088°, noise)
  double steer_jerk = 20.0;                             ///< (rad/s³)²·s

  double steer_rate_filter_tau = 0.03;  ///< s (kIntegrate)
};

/// One sampling instant's readings in SI units. NaN: that sensor has nothing this time.
struct ImuSample {
  double dt = 0;  ///< s since the previous sample (0: the first, or time did not advance)
  double gyro = std::numeric_limits<double>::quiet_NaN();   ///< rad/s, raw (bias in)
  double accel = std::numeric_limits<double>::quiet_NaN();  ///< m/s², lateral, raw
  double steer = std::numeric_limits<double>::quiet_NaN();  ///< rad
  double v = 0;   ///< m/s as measured
};

struct StateEstimate {
  double phi = 0, delta = 0, phi_dot = 0, delta_dot = 0;  ///< rad, rad, rad/s, rad/s
  double v = 0;                                           ///< m/s (as measured)
  double gyro_bias = 0;   ///< rad/s, the estimate
  double phi_sigma = 0;   ///< rad, the filter's own 1σ of φ̂ (kKalman)
  double bias_sigma = 0;  ///< rad/s, of the bias
};

class StateEstimator {
 public:
  /// Throws std::invalid_argument naming the field if a setting is out of range.
  explicit StateEstimator(const StateEstimatorConfig& config = {});

  /// Forgets everything.
  void Reset();

  /// The bicycle is held still, its roll `pendulum_roll` (the pendulum's reading): gathers
  /// the gyro's bias, the accelerometer's offset and the start roll (the means over the
  /// standstill so far). The next Update() starts rolling from them. **Real-time safe.**
  StateEstimate Hold(const ImuSample& s, double pendulum_roll);

  /// Starts rolling without a standstill from `roll` (bias unknown: 0 ± initial_bias_sigma,
  /// the accelerometer's offset taken as 0).
  void Start(double roll);

  /// One sample while rolling. **Real-time safe.**
  StateEstimate Update(const ImuSample& s);

  const StateEstimate& estimate() const { return out_; }
  /// The accelerometer's offset o (m/s²) found at standstill.
  double accel_offset() const { return accel_offset_; }
  /// Standstill samples the current calibration rests on.
  std::uint64_t hold_samples() const { return hold_n_; }
  /// Accelerometer samples used, and skipped by the innovation gate.
  std::uint64_t accel_used() const { return accel_used_; }
  std::uint64_t accel_gated() const { return accel_gated_; }
  const StateEstimatorConfig& config() const { return c_; }

  /// The roll filter's steady-state gains at the nominal period and speed v (straight
  /// ahead), for the docs and the tests: runs the filter's covariance to convergence.
  /// Not real-time. Returns [k_φ, k_b] of the accelerometer update and the error dynamics'
  /// spectral radius.
  struct SteadyState {
    double k_phi = 0, k_bias = 0, spectral_radius = 0;
  };
  SteadyState SteadyStateAt(double v) const;

 private:
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  using Vec3 = Eigen::Matrix<double, 3, 1>;
  using Mat3 = Eigen::Matrix<double, 3, 3>;

  void StartRolling();
  void PredictRoll(double dt);
  void PredictSteer(double dt);
  void UpdateSteer(double steer);
  void UpdateGyro(double gyro, bool freeze_bias);
  void UpdateAccel(double accel, double v);
  void Integrate(const ImuSample& s);  // kIntegrate
  void Output(const ImuSample& s);

  StateEstimatorConfig c_;
  // Roll filter.
  Vec4 x_ = Vec4::Zero();
  Mat4 p_ = Mat4::Zero();
  // Steer tracker.
  Vec3 s_ = Vec3::Zero();
  Mat3 ps_ = Mat3::Zero();
  bool steer_started_ = false;
  // Standstill calibration.
  bool holding_ = false, rolling_ = false;
  std::uint64_t hold_n_ = 0, hold_accel_n_ = 0;
  double hold_gyro_ = 0, hold_accel_ = 0, hold_roll_ = 0;  // sums
  double accel_offset_ = 0;
  // kIntegrate.
  double last_rate_ = 0, last_steer_ = 0, steer_rate_ = 0;
  // Gate.
  int gated_run_ = 0;
  std::uint64_t accel_used_ = 0, accel_gated_ = 0;
  StateEstimate out_;
};

}  // namespace riderless::plant
