#pragma once

/// @file
/// The rate gyro and the lateral accelerometer as real parts are: the gyro with white noise,
/// a bias that wanders (rate random walk) and a scale error; the accelerometer with noise,
/// a zero-g offset, a mounting tilt and a scale error, quantized. One model for the
/// simulator's chain (sensors.h) and the board emulator's raw readings (board_sensors.h), so
/// both feed the estimator the same kind of signal. Seeded; real-time safe (no allocation).

#include <cstdint>
#include <random>

#include "riderless/plant/imu_kinematics.h"
#include "riderless/plant/sensor_config.h"

namespace riderless::plant {

class InertialSensors {
 public:
  /// Takes the gyro and accelerometer fields of `config`; its own random stream from the seed.
  explicit InertialSensors(const SensorConfig& config);

  /// Back to the start: the bias at config.gyro_bias, the stream at its seed.
  void Reset();

  /// The gyro's reading (rad/s) for the true roll rate, `dt` after the previous reading
  /// (the bias walks over dt first). **Real-time safe.**
  double Gyro(double dt, double phi_dot);

  /// The accelerometer's reading (m/s²) for the frame's true motion. **Real-time safe.**
  double Accelerometer(const FrameMotion& motion);

  /// The gyro's bias now (rad/s): what the estimator should find.
  double gyro_bias() const { return bias_; }

 private:
  SensorConfig c_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  double bias_ = 0;
  double vib_1_ = 0, vib_2_ = 0;  // the vibration's last two white samples
};

}  // namespace riderless::plant
