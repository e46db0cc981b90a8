#include "riderless/plant/sensors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "riderless/model/require.h"

namespace riderless::plant {
namespace {

void Require(bool ok, const char* name, double value, const char* expected) {
  model::Require(ok, "SensorConfig.", name, value, expected);
}

StateEstimatorConfig EstimatorFor(const SensorConfig& c, double dt) {
  StateEstimatorConfig e = c.estimator;
  e.period = dt;
  e.steer_rate_filter_tau = c.steer_rate_filter_tau;
  return e;
}

}  // namespace

SensorChain::SensorChain(const SensorConfig& c, double dt)
    : c_(c), dt_(dt), rng_(c.seed), imu_(c), estimator_(EstimatorFor(c, dt > 0 ? dt : 0.01)) {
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
  Require(c.gyro_bias_walk >= 0, "gyro_bias_walk", c.gyro_bias_walk, "≥ 0 rad/s/√s");
  Require(std::isfinite(c.gyro_bias_drift), "gyro_bias_drift", c.gyro_bias_drift, "a finite rate in rad/s²");
  Require(std::abs(c.gyro_scale_error) < 0.5, "gyro_scale_error", c.gyro_scale_error,
          "a fraction in (−0.5, 0.5)");
  Require(c.accel_noise >= 0, "accel_noise", c.accel_noise, "≥ 0 m/s²");
  Require(c.accel_vibration >= 0, "accel_vibration", c.accel_vibration, "≥ 0 m/s² per m/s");
  Require(std::isfinite(c.accel_bias), "accel_bias", c.accel_bias, "a finite offset in m/s²");
  Require(std::abs(c.accel_mount_tilt) < 0.5, "accel_mount_tilt", c.accel_mount_tilt,
          "a tilt below 0.5 rad");
  Require(std::abs(c.accel_scale_error) < 0.5, "accel_scale_error", c.accel_scale_error,
          "a fraction in (−0.5, 0.5)");
  Require(c.accel_resolution >= 0, "accel_resolution", c.accel_resolution, "≥ 0 m/s²");
  Require(c.speed_scale >= 0.5 && c.speed_scale <= 2.0, "speed_scale", c.speed_scale,
          "a factor in [0.5, 2] (measured / true speed)");
  Require(c.hold_s >= 0 && c.hold_s <= 600, "hold_s", c.hold_s, "0 to 600 s");
  Require(c.steer_rate_filter_tau >= 0, "steer_rate_filter_tau", c.steer_rate_filter_tau,
          "≥ 0 s");
  Require(dt > 0, "(period)", dt, "> 0 s");
  spacing_ = 2.0 * std::numbers::pi * c.wheel_radius / c.encoder_plates;
  true_spacing_ = spacing_ / c.speed_scale;
}

void SensorChain::Reset(const model::Vector4& x0, double v0) {
  rng_.seed(c_.seed);
  unit_normal_.reset();
  imu_.Reset();
  estimator_.Reset();
  last_t_ = 0.0;
  last_s_ = 0.0;
  pulses_ = 0;
  // A plate passed the sensor at the release; the one before passed spacing/v0 earlier.
  pulse_t_ = 0.0;
  prev_pulse_t_ = v0 > 0 ? -true_spacing_ / v0 : -1e9;
  first_ = true;
  const double pendulum = x0(0) + c_.initial_roll_error;
  if (c_.estimator.mode == StateEstimatorConfig::Mode::kIntegrate) {
    estimator_.Start(pendulum);  // the prototype: no standstill, no bias removed
    return;
  }
  // Held still at x0: the wheel does not turn, the gyro and the accelerometer see the lean.
  FrameMotion still;
  still.phi = x0(0);
  still.delta = x0(1);
  const auto n = static_cast<int>(std::lround(c_.hold_s / dt_));
  for (int i = 0; i < n; ++i) {
    ImuSample s;
    s.dt = i == 0 ? 0.0 : dt_;
    s.gyro = imu_.Gyro(s.dt, 0.0);
    if (c_.accelerometer) s.accel = imu_.Accelerometer(still);
    s.steer = QuantizeSteer(x0(1));
    estimator_.Hold(s, pendulum);
  }
  if (n == 0) estimator_.Start(pendulum);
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

// Plate boundaries (on the wheel as it is) crossed since the last call, pulse times by
// linear interpolation of the distance, counted on the timer grid; the speed as the host
// computes it (its nominal plate spacing over the pulse period).
double SensorChain::EncoderSpeed(double t, double distance) {
  const auto plates = static_cast<std::int64_t>(std::floor(distance / true_spacing_));
  if (plates > pulses_ && distance > last_s_) {
    auto pulse_time = [&](std::int64_t n) {
      const double s = static_cast<double>(n) * true_spacing_;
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
  double v = 0.0;
  if (pulse_t_ > prev_pulse_t_) v = spacing_ / (pulse_t_ - prev_pulse_t_);
  if (t > pulse_t_) v = std::min(v, spacing_ / (t - pulse_t_));
  return v;
}

PlantState SensorChain::Measure(std::uint64_t k, double t, const TrueMotion& m) {
  ImuSample s;
  s.dt = first_ ? 0.0 : t - last_sample_t_;
  first_ = false;
  last_sample_t_ = t;
  s.v = EncoderSpeed(t, m.distance);
  s.gyro = imu_.Gyro(s.dt, m.x(2));
  if (c_.accelerometer) {
    FrameMotion fm;
    fm.phi = m.x(0);
    fm.phi_ddot = m.x_dot(2);
    fm.delta = m.x(1);
    fm.delta_dot = m.x(3);
    fm.delta_ddot = m.x_dot(3);
    fm.v = m.v;
    fm.v_dot = m.v_dot;
    s.accel = imu_.Accelerometer(fm);
  }
  s.steer = QuantizeSteer(m.x(1));
  const StateEstimate e = estimator_.Update(s);

  PlantState out;
  out.t = t;
  out.period = k;
  out.phi = e.phi;
  out.delta = e.delta;
  out.phi_dot = e.phi_dot;
  out.delta_dot = e.delta_dot;
  out.v = e.v;
  return out;
}

PlantState SensorChain::Measure(std::uint64_t k, double t, const model::Vector4& x,
                                double distance, double v) {
  TrueMotion m;
  m.x = x;
  m.x_dot << x(2), x(3), 0.0, 0.0;
  m.distance = distance;
  m.v = v;
  return Measure(k, t, m);
}

}  // namespace riderless::plant
