#pragma once

// The board's half of the sensor chain, for riderless-board-emulator: from the simulated
// bicycle's true state to the raw readings a version-1 board sends (board/PROTOCOL.md),
// with the simulator's noise model (SensorConfig: gyro noise and bias, ADC noise, the
// encoder's timer grid). Private to plant/.

#include <cstdint>
#include <random>

#include "riderless/board/calibration.h"
#include "riderless/board/protocol.h"
#include "riderless/model/lpv_model.h"
#include "riderless/plant/sensors.h"

namespace riderless::plant {

class BoardSensors {
 public:
  BoardSensors(const board::Calibration& calibration, const SensorConfig& noise);

  /// The bicycle is released at board time `t` rolling at `v0`: a plate has just passed the
  /// Hall sensor and the one before it passed spacing/v0 earlier (the operator's push).
  void Release(double t, double v0);

  /// Raw readings at board time `t` (s) for the true state `x`, the distance rolled since the
  /// release (m); only the reading fields of the frame are set. `held`: before the release
  /// (the wheel does not turn). Call in time order.
  board::SensorFrame Sample(double t, const model::Vector4& x, double distance);

 private:
  std::uint16_t Adc(double volts);

  board::Calibration cal_;
  SensorConfig noise_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  bool released_ = false;
  double last_t_ = 0, last_s_ = 0;
  std::int64_t plates_ = 0;  // plate boundaries passed since the release
  std::uint32_t pulses_ = 0;
  double pulse_t_ = 0, prev_pulse_t_ = 0;
};

}  // namespace riderless::plant
