#include "riderless/plant/board_estimator.h"

#include <algorithm>
#include <cmath>

namespace riderless::plant {

BoardEstimator::BoardEstimator(const EstimatorConfig& config) : c_(config) {}

void BoardEstimator::Reset() { *this = BoardEstimator(c_); }

PlantState BoardEstimator::Update(const board::SensorFrame& f) {
  const board::Calibration& cal = c_.calibration;
  double dt = 0;
  if (first_) {
    first_ = false;
  } else {
    // Unsigned differences unwrap the 32-bit clock and the 16-bit sequence.
    const std::uint32_t step_us = f.board_time_us - last_time_us_;
    const auto step_seq = static_cast<std::uint16_t>(f.sequence - last_seq_);
    if (step_us == 0 || step_us > 0x80000000u || step_seq == 0 || step_seq > 0x8000u) {
      ++time_faults_;  // not after the last frame: integrate nothing over it
    } else {
      dt = static_cast<double>(step_us) * 1e-6;
      t_us_ += step_us;
      period_ += step_seq;
    }
  }
  last_time_us_ = f.board_time_us;
  last_seq_ = f.sequence;

  // Speed from the encoder.
  const double spacing = cal.PlateSpacing();
  double v = 0;
  if (f.pulse_period_us > 0) v = spacing / (static_cast<double>(f.pulse_period_us) * 1e-6);
  if (f.since_pulse_us > 0) v = std::min(v, spacing / (static_cast<double>(f.since_pulse_us) * 1e-6));
  const bool still = f.pulse_period_us == 0 ||
                     static_cast<double>(f.since_pulse_us) * 1e-6 >= c_.standstill_after_s;

  const double gyro = cal.GyroFromCounts(f.gyro);
  const double pendulum = cal.PendulumFromAdc(f.pendulum_adc);
  if (still) {
    if (!standstill_) {  // stopped again: a new standstill, new estimates
      still_n_ = 0;
      still_gyro_sum_ = still_pendulum_sum_ = 0;
    }
    ++still_n_;
    still_gyro_sum_ += gyro;
    still_pendulum_sum_ += pendulum;
    bias_ = still_gyro_sum_ / static_cast<double>(still_n_);
    pendulum_mean_ = still_pendulum_sum_ / static_cast<double>(still_n_);
    roll_ = pendulum_mean_;  // held still: the pendulum is the roll
    last_rate_ = 0;
    v = 0;
  } else {
    // Moving: bias and start roll frozen at their standstill values; integrate.
    const double rate = gyro - bias_;
    // Leaving a standstill, the bicycle was held at the last still frame: it can have moved
    // for at most the one period before this frame, however long ago that frame was (the
    // host does not read the line during the bus handshake, so the gap is often 0.5 s; the
    // trapezoid over it multiplied this one noisy rate sample fifty times, a start-roll error
    // of up to 0.1°, seen as a 1° roll left at the end of the slap experiment).
    const double span = standstill_ ? std::min(dt, cal.period_s) : dt;
    if (span > 0) roll_ += 0.5 * (rate + last_rate_) * span;
    last_rate_ = rate;
  }
  standstill_ = still;

  const double delta = cal.SteerFromAdc(f.steer_adc);
  if (dt > 0) {
    const double raw = (delta - last_delta_) / dt;
    const double a = c_.steer_rate_filter_tau > 0 ? std::exp(-dt / c_.steer_rate_filter_tau) : 0.0;
    steer_rate_ = a * steer_rate_ + (1.0 - a) * raw;
  }
  last_delta_ = delta;

  PlantState s;
  s.t = static_cast<double>(t_us_) * 1e-6;
  s.period = static_cast<std::uint64_t>(period_);
  s.phi = roll_;
  s.delta = delta;
  s.phi_dot = still ? gyro - bias_ : last_rate_;
  s.delta_dot = steer_rate_;
  s.v = v;
  return s;
}

}  // namespace riderless::plant
