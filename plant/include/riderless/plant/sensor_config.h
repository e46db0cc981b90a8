#pragma once

/// @file
/// What the simulated sensors are like (SensorConfig), shared by the simulator's chain
/// (sensors.h), the inertial parts' model (inertial_sensors.h) and the board emulator; and
/// the true motion they sample (TrueMotion).

#include <cstdint>
#include <numbers>

#include "riderless/model/lpv_model.h"
#include "riderless/plant/imu_kinematics.h"
#include "riderless/plant/state_estimator.h"

namespace riderless::plant {

struct SensorConfig {
  bool enabled = false;
  std::uint64_t seed = 1;

  int encoder_plates = 36;
  double wheel_radius = 0.35;           ///< m (a city bicycle's 28" wheel; not in the paper)
  double encoder_timer_resolution = 25e-6;  ///< s (the AC 800PEC's basic cycle)

  double pot_range = 30.0 * std::numbers::pi / 180.0;  ///< ±rad over the voltage span
  double pot_v_low = 1.1;   ///< V at −pot_range
  double pot_v_high = 2.0;  ///< V at +pot_range
  int adc_bits = 12;
  double adc_v_min = 0.0;  ///< V (assumed)
  double adc_v_max = 5.0;  ///< V (assumed)
  double adc_noise_counts = 0.5;  ///< standard deviation, ADC counts

  double gyro_noise = 0.2 * std::numbers::pi / 180.0;   ///< rad/s, std dev per sample
  double gyro_bias = 0.05 * std::numbers::pi / 180.0;   ///< rad/s at the start (drifts φ by 0.5° in 10 s)
  /// The bias wanders (rate random walk): σ grows as gyro_bias_walk·√t, 0.18 °/s after an
  /// hour (a rate-grade MEMS gyro's in-run drift is 10–1000 °/h; docs/sensors.md).
  double gyro_bias_walk = 0.003 * std::numbers::pi / 180.0;  ///< rad/s per √s
  /// A steady trend on top (a part warming up), rad/s per s; 0 by default.
  double gyro_bias_drift = 0.0;
  double gyro_scale_error = 0.01;  ///< reading = (1 + e)·φ̇ + bias + noise (rate grade: 0.1–1 %)
  double initial_roll_error = 0.0;  ///< rad, error of the pendulum's initial roll reading

  /// A lateral accelerometer on the rear frame (not on the paper's prototype: what the
  /// estimator needs to find the gyro's bias while rolling). Its reading: (1 + scale)·(f_lat·cos ε
  /// + f_up·sin ε) + bias + noise, f_lat and f_up from imu_kinematics.h at `mount`, ε the
  /// mounting tilt about the frame's x axis; quantized to accel_resolution.
  bool accelerometer = true;
  ImuMount mount;                       ///< where it truly is (and the bicycle's geometry)
  double accel_noise = 0.02;            ///< m/s², std dev per sample: the part's own (≈ 2 mg at 100 Hz)
  /// Rolling, the frame vibrates: this rms per m/s of speed (0.3 m/s² at 1 m/s, 0.9 at
  /// 3 m/s; an assumption for a paved road: measure it), with no power at low frequency (an
  /// oscillating displacement's acceleration: inertial_sensors.cc).
  double accel_vibration = 0.3;         ///< m/s² per (m/s)
  double accel_bias = 0.2;              ///< m/s² (20 mg: a MEMS part's zero-g offset)
  double accel_mount_tilt = 1.0 * std::numbers::pi / 180.0;  ///< rad, ε (a bracket on a tube)
  double accel_scale_error = 0.02;      ///< fraction
  double accel_resolution = 0.001;      ///< m/s² per count (the board link's unit)

  /// Measured speed / true speed: the wheel's true radius is wheel_radius / speed_scale (a
  /// tyre's pressure and load change its rolling radius by a few %; `--speed-scale`).
  double speed_scale = 1.0;
  /// The bicycle is held still this long before the release, at the run's initial state
  /// (what the estimator calibrates the gyro bias and the accelerometer's offset on).
  double hold_s = 1.0;
  /// The host's estimator (state_estimator.h; its period is the simulator's). kKalman (the
  /// default): bias estimated, accelerometer-aided. kIntegrate: the prototype's chain, the
  /// raw gyro's integral from the pendulum (no bias removed, no standstill) and a filtered
  /// steer difference: what fell after 30 s in issue 29.
  StateEstimatorConfig estimator;

  double steer_rate_filter_tau = 0.03;  ///< s, the kIntegrate differentiator's filter (copied to estimator)
};

/// The true motion at a sampling instant, for the sensors.
struct TrueMotion {
  model::Vector4 x = model::Vector4::Zero();      ///< [φ, δ, φ̇, δ̇]
  model::Vector4 x_dot = model::Vector4::Zero();  ///< ẋ (φ̈ and δ̈ in entries 2 and 3)
  double distance = 0;  ///< m rolled since t = 0
  double v = 0;         ///< m/s
  double v_dot = 0;     ///< m/s²
};

}  // namespace riderless::plant
