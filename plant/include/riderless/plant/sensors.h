#pragma once

/// @file
/// The prototype's measurement chain (Cerone et al. 2010, "Sensors") and what a real
/// bicycle's parts add to it, optional in the simulator (off by default) and seeded so that
/// runs are reproducible (docs/sensors.md):
///  * speed: Hall sensor and 36 plates on the rear wheel; v = 2π r_w / (36 · T_p) from the
///    time T_p between the last two pulses, counted on the controller's basic cycle (25 µs);
///    bounded above by plate spacing / time since the last pulse, so it falls when pulses
///    stop; scaled by a wheel-radius error (speed_scale);
///  * steer angle: the servo's potentiometer, linear 1.1–2.0 V over ±30°, read by a 12-bit ADC
///    (the ADC's input range is not given in the paper: 0–5 V assumed, ≈ 0.09° per count);
///  * roll rate: a rate gyro with white noise, a wandering bias and a scale error, and a
///    lateral accelerometer (inertial_sensors.h);
///  * the state from them by the host's estimator (state_estimator.h), after a standstill
///    hold at the initial state (the pendulum's roll, the bias and the accelerometer's offset).
/// Real-time safe: no allocation after construction.

#include <cstdint>
#include <random>

#include "riderless/model/lpv_model.h"
#include "riderless/plant/inertial_sensors.h"
#include "riderless/plant/plant_interface.h"
#include "riderless/plant/sensor_config.h"
#include "riderless/plant/state_estimator.h"

namespace riderless::plant {

class SensorChain {
 public:
  /// Throws std::invalid_argument naming the field if a value is out of range.
  SensorChain(const SensorConfig& config, double dt);

  /// Starts a run in the state x0 rolling at v0 (the encoder has been pulsing at v0 before
  /// the release). Before it the bicycle was held still at x0 for hold_s (the estimator
  /// calibrates on that; only φ(0) is known to it, through the pendulum).
  void Reset(const model::Vector4& x0, double v0);

  /// The measured state at the start of period k (time t), given the true motion. Call once
  /// per period, in order. **Real-time safe.**
  PlantState Measure(std::uint64_t k, double t, const TrueMotion& truth);

  /// As above with only the state, the distance and the speed known (no roll or steer
  /// acceleration for the accelerometer, the speed taken as constant).
  PlantState Measure(std::uint64_t k, double t, const model::Vector4& x, double distance,
                     double v);

  const StateEstimator& estimator() const { return estimator_; }
  const InertialSensors& inertial() const { return imu_; }

 private:
  double QuantizeSteer(double delta);
  double EncoderSpeed(double t, double distance);

  SensorConfig c_;
  double dt_;
  double spacing_;       // m of travel per plate, as the host believes (the nominal radius)
  double true_spacing_;  // m of travel per plate on the wheel as it is
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  InertialSensors imu_;
  StateEstimator estimator_;
  // Encoder.
  double last_t_ = 0.0, last_s_ = 0.0;
  double pulse_t_ = 0.0, prev_pulse_t_ = 0.0;
  std::int64_t pulses_ = 0;
  double last_sample_t_ = 0.0;
  bool first_ = true;
};

}  // namespace riderless::plant
