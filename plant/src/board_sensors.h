#pragma once

// The board's half of the sensor chain, for riderless-board-emulator: from the simulated
// bicycle's true motion to the raw readings a board sends (board/PROTOCOL.md; the
// accelerometer from version 2), with the simulator's sensor model (SensorConfig: the
// gyro's and accelerometer's, inertial_sensors.h; ADC noise; the encoder's timer grid and
// the wheel's true radius, speed_scale). Private to plant/.

#include <cstdint>
#include <random>

#include "riderless/board/calibration.h"
#include "riderless/board/protocol.h"
#include "riderless/model/lpv_model.h"
#include "riderless/plant/inertial_sensors.h"
#include "riderless/plant/sensors.h"

namespace riderless::plant {

class BoardSensors {
 public:
  BoardSensors(const board::Calibration& calibration, const SensorConfig& noise);

  /// The bicycle is released at board time `t` rolling at `v0`: a plate has just passed the
  /// Hall sensor and the one before it passed spacing/v0 earlier (the operator's push).
  void Release(double t, double v0);

  /// Raw readings at board time `t` (s) for the true motion (its distance: since the
  /// release, m); only the reading fields of the frame are set (and its version). Before
  /// the release the wheel does not turn. Call in time order.
  board::SensorFrame Sample(double t, const TrueMotion& truth, std::uint8_t version);

 private:
  std::uint16_t Adc(double volts);

  board::Calibration cal_;
  SensorConfig noise_;
  InertialSensors imu_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  bool released_ = false;
  double last_t_ = 0, last_s_ = 0;
  double last_sample_t_ = -1;  // < 0: no sample yet
  std::int64_t plates_ = 0;  // plate boundaries passed since the release
  std::uint32_t pulses_ = 0;
  double pulse_t_ = 0, prev_pulse_t_ = 0;
};

}  // namespace riderless::plant
