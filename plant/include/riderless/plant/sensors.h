#pragma once

/// @file
/// The prototype's measurement chain (Cerone et al. 2010, "Sensors"), optional in the
/// simulator (off by default) and seeded so that runs are reproducible:
///  * speed: Hall sensor and 36 plates on the rear wheel; v = 2π r_w / (36 · T_p) from the
///    time T_p between the last two pulses, counted on the controller's basic cycle (25 µs);
///    bounded above by plate spacing / time since the last pulse, so it falls when pulses stop;
///  * steer angle: the servo's potentiometer, linear 1.1–2.0 V over ±30°, read by a 12-bit ADC
///    (the ADC's input range is not given in the paper: 0–5 V assumed, ≈ 0.08° per count);
///  * roll rate: a rate gyro with white noise and a constant bias;
///  * roll angle: the integral of the gyro from the initial roll (the pendulum reading);
///  * steer rate: first-order filtered differentiation of the measured steer angle.
/// Real-time safe: no allocation after construction.

#include <cstdint>
#include <numbers>
#include <random>

#include "riderless/model/lpv_model.h"
#include "riderless/plant/plant_interface.h"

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
  double gyro_bias = 0.05 * std::numbers::pi / 180.0;   ///< rad/s (drifts φ by 0.5° in 10 s)
  double initial_roll_error = 0.0;  ///< rad, error of the pendulum's initial roll reading

  double steer_rate_filter_tau = 0.03;  ///< s, time constant of the differentiator's filter
};

class SensorChain {
 public:
  /// Throws std::invalid_argument naming the field if a value is out of range.
  SensorChain(const SensorConfig& config, double dt);

  /// Starts a run at rest in the state x0 (only φ(0) is known to the chain, through the
  /// pendulum) rolling at v0 (the encoder has been pulsing at v0 before the release).
  void Reset(const model::Vector4& x0, double v0);

  /// The measured state at the start of period k (time t), given the true state, the
  /// distance rolled since t = 0 and the true speed. Call once per period, in order.
  /// **Real-time safe.**
  PlantState Measure(std::uint64_t k, double t, const model::Vector4& x, double distance,
                     double v);

 private:
  double QuantizeSteer(double delta);

  SensorConfig c_;
  double dt_;
  double spacing_;  // m of travel per plate
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
  // Encoder.
  double last_t_ = 0.0, last_s_ = 0.0;
  double pulse_t_ = 0.0, prev_pulse_t_ = 0.0;
  std::int64_t pulses_ = 0;
  // Roll integration and steer differentiation.
  double roll_ = 0.0, last_gyro_ = 0.0;
  double last_delta_ = 0.0, steer_rate_ = 0.0;
  bool first_ = true;
};

}  // namespace riderless::plant
