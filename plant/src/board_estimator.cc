#include "riderless/plant/board_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace riderless::plant {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

StateEstimatorConfig StateConfig(const EstimatorConfig& c) {
  StateEstimatorConfig e = c.estimator;
  e.period = c.calibration.period_s;
  e.steer_rate_filter_tau = c.steer_rate_filter_tau;
  return e;
}

}  // namespace

BoardEstimator::BoardEstimator(const EstimatorConfig& config)
    : c_(config), est_(StateConfig(config)) {}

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
  version_ = f.version;

  // Speed from the encoder.
  const double spacing = cal.PlateSpacing();
  double v = 0;
  if (f.pulse_period_us > 0) v = spacing / (static_cast<double>(f.pulse_period_us) * 1e-6);
  if (f.since_pulse_us > 0) v = std::min(v, spacing / (static_cast<double>(f.since_pulse_us) * 1e-6));
  const bool still = f.pulse_period_us == 0 ||
                     static_cast<double>(f.since_pulse_us) * 1e-6 >= c_.standstill_after_s;

  // The readings in SI units; what the board flags as broken is not read at all.
  ImuSample s;
  s.dt = dt;
  s.gyro = (f.status & board::status::kGyroFault) != 0 ? kNaN : cal.GyroFromCounts(f.gyro);
  s.steer = (f.status & board::status::kSteerPotFault) != 0 ? kNaN : cal.SteerFromAdc(f.steer_adc);
  if (f.version >= 2 && (f.status & board::status::kAccelFault) == 0) s.accel = cal.AccelFromCounts(f.accel_lat);
  s.v = still ? 0.0 : v;
  StateEstimate e;
  if (still) {
    if (!standstill_) {  // stopped again: a new standstill, new estimates
      still_n_ = 0;
      still_pendulum_sum_ = 0;
    }
    const double pendulum = cal.PendulumFromAdc(f.pendulum_adc);
    ++still_n_;
    still_pendulum_sum_ += pendulum;
    pendulum_mean_ = still_pendulum_sum_ / static_cast<double>(still_n_);
    e = est_.Hold(s, pendulum);  // held still: the pendulum is the roll
    still_bias_ = e.gyro_bias;
  } else {
    // Leaving a standstill, the bicycle was held at the last still frame: it can have moved
    // for at most the one period before this frame, however long ago that frame was (the
    // host does not read the line during the bus handshake, so the gap is often 0.5 s; the
    // trapezoid over it multiplied this one noisy rate sample fifty times, a start-roll error
    // of up to 0.1°, seen as a 1° roll left at the end of the slap experiment).
    if (standstill_) s.dt = std::min(dt, cal.period_s);
    e = est_.Update(s);
  }
  standstill_ = still;

  PlantState out;
  out.t = static_cast<double>(t_us_) * 1e-6;
  out.period = static_cast<std::uint64_t>(period_);
  out.phi = e.phi;
  out.delta = e.delta;
  out.phi_dot = e.phi_dot;
  out.delta_dot = e.delta_dot;
  out.v = s.v;
  return out;
}

}  // namespace riderless::plant
