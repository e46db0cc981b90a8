#include "board_sensors.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace riderless::plant {
namespace {

std::uint32_t Microseconds(double s) {
  const double us = std::floor(s * 1e6);
  if (!(us > 0)) return 0;
  return us >= 4294967295.0 ? std::numeric_limits<std::uint32_t>::max()
                            : static_cast<std::uint32_t>(us);
}

}  // namespace

BoardSensors::BoardSensors(const board::Calibration& calibration, const SensorConfig& noise)
    : cal_(calibration), noise_(noise), imu_(noise), rng_(noise.seed) {}

void BoardSensors::Release(double t, double v0) {
  released_ = true;
  last_t_ = t;
  last_s_ = 0;
  plates_ = 0;
  ++pulses_;
  pulse_t_ = t;
  prev_pulse_t_ = v0 > 0 ? t - cal_.PlateSpacing() / noise_.speed_scale / v0 : t;
}

std::uint16_t BoardSensors::Adc(double volts) {
  double counts = cal_.VoltsToAdc(volts) + noise_.adc_noise_counts * unit_(rng_);
  counts = std::clamp(std::round(counts), 0.0, static_cast<double>(cal_.adc_full_scale));
  return static_cast<std::uint16_t>(counts);
}

board::SensorFrame BoardSensors::Sample(double t, const TrueMotion& truth, std::uint8_t version) {
  board::SensorFrame f;
  f.version = version;
  const model::Vector4& x = truth.x;
  const double distance = truth.distance;
  // Encoder: the plate boundaries passed since the last sample, their times by linear
  // interpolation of the distance, counted on the timer grid. The wheel's true radius is
  // the calibration's / speed_scale, so the host's speed is speed_scale × the true one.
  const double spacing = cal_.PlateSpacing() / noise_.speed_scale;
  if (released_) {
    const auto plates = static_cast<std::int64_t>(std::floor(distance / spacing));
    if (plates > plates_ && distance > last_s_) {
      auto pulse_time = [&](std::int64_t n) {
        const double s = static_cast<double>(n) * spacing;
        const double tp = last_t_ + (s - last_s_) / (distance - last_s_) * (t - last_t_);
        const double grid = noise_.encoder_timer_resolution;
        return grid > 0 ? std::floor(tp / grid) * grid : tp;
      };
      prev_pulse_t_ = plates - 1 > plates_ ? pulse_time(plates - 1) : pulse_t_;
      pulse_t_ = pulse_time(plates);
      pulses_ += static_cast<std::uint32_t>(plates - plates_);
      plates_ = plates;
    }
    last_t_ = t;
    last_s_ = distance;
    f.pulse_period_us = std::max<std::uint32_t>(1, Microseconds(pulse_t_ - prev_pulse_t_));
    f.since_pulse_us = Microseconds(t - pulse_t_);
  }
  f.wheel_pulses = pulses_;

  // Gyro: the true roll rate with the part's errors, in 0.01 °/s counts (saturating).
  const double dt = last_sample_t_ < 0 ? 0.0 : t - last_sample_t_;
  last_sample_t_ = t;
  const double gyro = imu_.Gyro(dt, x(2));
  const double counts = std::clamp(std::round(gyro / cal_.gyro_rad_s_per_count), -32767.0, 32767.0);
  f.gyro = static_cast<std::int16_t>(counts);
  // Accelerometer (version 2), in 1 mm/s² counts (saturating).
  if (version >= 2 && noise_.accelerometer) {
    FrameMotion fm;
    fm.phi = x(0);
    fm.phi_ddot = truth.x_dot(2);
    fm.delta = x(1);
    fm.delta_dot = x(3);
    fm.delta_ddot = truth.x_dot(3);
    fm.v = released_ ? truth.v : 0.0;
    fm.v_dot = released_ ? truth.v_dot : 0.0;
    const double a = imu_.Accelerometer(fm);
    f.accel_lat = static_cast<std::int16_t>(
        std::clamp(std::round(a / cal_.accel_m_s2_per_count), -32767.0, 32767.0));
  } else if (version >= 2) {
    f.status |= board::status::kAccelFault;  // fitted but absent: a board says so
  }

  // Steer pot (saturating at its mechanical ends) and the roll pendulum, through the ADC.
  const double lo = std::min(cal_.steer_v_low, cal_.steer_v_high);
  const double hi = std::max(cal_.steer_v_low, cal_.steer_v_high);
  f.steer_adc = Adc(std::clamp(cal_.SteerRadToVolts(x(1)), lo, hi));
  // The pendulum swings about the true roll (the paper averages its oscillation): 0.3° at
  // 1.5 Hz.
  const double swing = 0.3 * M_PI / 180.0 * std::sin(2 * M_PI * 1.5 * t);
  f.pendulum_adc = Adc(cal_.pendulum_v_zero + (x(0) + swing) * cal_.pendulum_v_per_rad);
  return f;
}

}  // namespace riderless::plant
