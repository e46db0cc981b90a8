#pragma once

/// @file
/// The host's half of the sensor chain: from a board's raw readings (board/PROTOCOL.md) to
/// the state x = [φ, δ, φ̇, δ̇] and the speed, in SI units, on the board's clock:
///  * speed from the rear-wheel encoder: plate spacing / time between the last two pulses,
///    bounded by plate spacing / time since the last pulse (so it falls when pulses stop);
///  * standstill (no pulse for standstill_after_s): the gyro's mean is its bias, the
///    pendulum's mean the roll (the paper's initial condition), the accelerometer's mean
///    against the pendulum its offset (StateEstimator::Hold);
///  * rolling: the state estimator (state_estimator.h) over the board's own time steps (a
///    lost frame widens the step, it does not drop an interval): the roll and the gyro's
///    bias from the gyro and, from a version-2 board, the accelerometer; the steer rate by
///    an observer. A version-1 board has no accelerometer: the bias stays as found at
///    standstill and the roll integrates it (the prototype's way).
/// A sensor the board flags as faulty is not read. Real-time safe: no allocation.

#include <cstdint>

#include "riderless/board/calibration.h"
#include "riderless/board/protocol.h"
#include "riderless/plant/plant_interface.h"
#include "riderless/plant/state_estimator.h"

namespace riderless::plant {

struct EstimatorConfig {
  board::Calibration calibration;
  /// The state estimator's settings (its period is the calibration's). Mode kIntegrate is
  /// the gateway as it was before issue 29: the standstill bias, frozen, and a filtered
  /// steer difference.
  StateEstimatorConfig estimator;
  double steer_rate_filter_tau = 0.03;  ///< s (kIntegrate; as the simulator's chain)
  /// No encoder pulse for this long: the wheel stands still (v = 0), and the gyro reading is
  /// taken as bias. 0.5 s is a pulse every 6 cm at 0.12 m/s, far below any balancing speed.
  double standstill_after_s = 0.5;
};

class BoardEstimator {
 public:
  explicit BoardEstimator(const EstimatorConfig& config = {});

  /// Forgets everything (a new board session).
  void Reset();

  /// One sensor frame, in sequence order (gaps allowed). Returns the state at its sampling:
  /// t is board time since the first frame, period the frame count since then (from the
  /// sequence, so lost frames leave gaps). **Real-time safe.**
  PlantState Update(const board::SensorFrame& frame);

  /// The wheel has not turned for standstill_after_s.
  bool standstill() const { return standstill_; }
  /// Frames seen standing still since the last motion (what the bias and roll rest on).
  std::uint64_t standstill_frames() const { return still_n_; }
  /// The gyro bias (rad/s) and the pendulum's mean roll (rad) found at the last standstill
  /// (rolling, the estimator tracks the bias on from there: state_estimator().estimate()).
  double gyro_bias() const { return still_bias_; }
  double pendulum_roll() const { return pendulum_mean_; }
  /// The estimator itself (its accelerometer offset, sample counts, uncertainties).
  const StateEstimator& state_estimator() const { return est_; }
  /// The protocol version of the last frame (1: no accelerometer).
  int board_version() const { return version_; }
  /// Frames whose board time did not advance (a board reset or a replayed frame): their
  /// readings update nothing that integrates.
  std::uint64_t time_faults() const { return time_faults_; }

 private:
  EstimatorConfig c_;
  bool first_ = true;
  std::uint32_t last_time_us_ = 0;
  std::uint16_t last_seq_ = 0;
  std::int64_t t_us_ = 0;     // board time since the first frame, unwrapped
  std::int64_t period_ = 0;   // frames since the first, unwrapped from the sequence
  bool standstill_ = true;
  std::uint64_t still_n_ = 0;
  double still_pendulum_sum_ = 0, pendulum_mean_ = 0, still_bias_ = 0;
  StateEstimator est_;
  int version_ = 0;
  std::uint64_t time_faults_ = 0;
};

}  // namespace riderless::plant
