#include "riderless/plant/sensors.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "riderless/model/require.h"

namespace riderless::plant {
namespace {

void Require(bool ok, const char* name, double value, const char* expected) {
  model::Require(ok, "SensorConfig.", name, value, expected);
}

}  // namespace

SensorChain::SensorChain(const SensorConfig& c, double dt) : c_(c), dt_(dt), rng_(c.seed) {
  Require(c.encoder_plates > 0, "encoder_plates", c.encoder_plates, "a positive count");
  Require(c.wheel_radius > 0, "wheel_radius", c.wheel_radius, "a positive radius in m");
  Require(c.encoder_timer_resolution >= 0, "encoder_timer_resolution",
          c.encoder_timer_resolution, "≥ 0 s");
  Require(c.pot_range > 0, "pot_range", c.pot_range, "a positive angle in rad");
  Require(c.pot_v_high != c.pot_v_low, "pot_v_high", c.pot_v_high, "≠ pot_v_low");
  Require(c.adc_bits >= 1 && c.adc_bits <= 24, "adc_bits", c.adc_bits, "1..24");
  Require(c.adc_v_max > c.adc_v_min, "adc_v_max", c.adc_v_max, "> adc_v_min");
  Require(c.adc_noise_counts >= 0, "adc_noise_counts", c.adc_noise_counts, "≥ 0");
  Require(c.gyro_noise >= 0, "gyro_noise", c.gyro_noise, "≥ 0 rad/s");
  Require(std::isfinite(c.gyro_bias), "gyro_bias", c.gyro_bias, "a finite rate in rad/s");
  Require(c.steer_rate_filter_tau >= 0, "steer_rate_filter_tau", c.steer_rate_filter_tau,
          "≥ 0 s");
  Require(dt > 0, "(period)", dt, "> 0 s");
  spacing_ = 2.0 * std::numbers::pi * c.wheel_radius / c.encoder_plates;
}

void SensorChain::Reset(const model::Vector4& x0, double v0) {
  rng_.seed(c_.seed);
  unit_normal_.reset();
  last_t_ = 0.0;
  last_s_ = 0.0;
  pulses_ = 0;
  // A plate passed the sensor at the release; the one before passed spacing/v0 earlier.
  pulse_t_ = 0.0;
  prev_pulse_t_ = v0 > 0 ? -spacing_ / v0 : -1e9;
  roll_ = x0(0) + c_.initial_roll_error;
  last_gyro_ = 0.0;
  steer_rate_ = 0.0;
  first_ = true;
}

double SensorChain::QuantizeSteer(double delta) {
  const double v_mid = 0.5 * (c_.pot_v_low + c_.pot_v_high);
  const double v_per_rad = (c_.pot_v_high - c_.pot_v_low) / (2.0 * c_.pot_range);
  double volts = v_mid + delta * v_per_rad;
  volts = std::clamp(volts, std::min(c_.pot_v_low, c_.pot_v_high),
                     std::max(c_.pot_v_low, c_.pot_v_high));  // the pot's mechanical end
  const double full = std::ldexp(1.0, c_.adc_bits) - 1.0;
  double counts = (volts - c_.adc_v_min) / (c_.adc_v_max - c_.adc_v_min) * full;
  counts += c_.adc_noise_counts * unit_normal_(rng_);
  counts = std::clamp(std::round(counts), 0.0, full);
  const double measured_volts = c_.adc_v_min + counts / full * (c_.adc_v_max - c_.adc_v_min);
  return (measured_volts - v_mid) / v_per_rad;
}

PlantState SensorChain::Measure(std::uint64_t k, double t, const model::Vector4& x,
                                double distance, double v) {
  // Encoder: plate boundaries crossed since the last call, pulse times by linear interpolation
  // of the distance, counted on the timer grid.
  const auto plates = static_cast<std::int64_t>(std::floor(distance / spacing_));
  if (plates > pulses_ && distance > last_s_) {
    auto pulse_time = [&](std::int64_t n) {
      const double s = static_cast<double>(n) * spacing_;
      const double tp = last_t_ + (s - last_s_) / (distance - last_s_) * (t - last_t_);
      return c_.encoder_timer_resolution > 0
                 ? std::floor(tp / c_.encoder_timer_resolution) * c_.encoder_timer_resolution
                 : tp;
    };
    prev_pulse_t_ = plates - 1 > pulses_ ? pulse_time(plates - 1) : pulse_t_;
    pulse_t_ = pulse_time(plates);
    pulses_ = plates;
  }
  last_t_ = t;
  last_s_ = distance;
  double v_meas = 0.0;
  if (pulse_t_ > prev_pulse_t_) v_meas = spacing_ / (pulse_t_ - prev_pulse_t_);
  if (t > pulse_t_) v_meas = std::min(v_meas, spacing_ / (t - pulse_t_));

  // Gyro and its integral (trapezoidal, as a 10 ms discrete integrator would).
  const double gyro = x(2) + c_.gyro_bias + c_.gyro_noise * unit_normal_(rng_);
  if (!first_) roll_ += 0.5 * (gyro + last_gyro_) * dt_;
  last_gyro_ = gyro;

  // Potentiometer and filtered differentiation.
  const double delta = QuantizeSteer(x(1));
  if (!first_) {
    const double raw = (delta - last_delta_) / dt_;
    const double a = c_.steer_rate_filter_tau > 0 ? std::exp(-dt_ / c_.steer_rate_filter_tau) : 0.0;
    steer_rate_ = a * steer_rate_ + (1.0 - a) * raw;
  }
  last_delta_ = delta;
  first_ = false;
  (void)v;

  PlantState s;
  s.t = t;
  s.period = k;
  s.phi = roll_;
  s.delta = delta;
  s.phi_dot = gyro;
  s.delta_dot = steer_rate_;
  s.v = v_meas;
  return s;
}

}  // namespace riderless::plant
