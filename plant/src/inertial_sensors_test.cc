#include "riderless/plant/inertial_sensors.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SensorConfig Quiet() {
  SensorConfig c;
  c.gyro_noise = 0;
  c.gyro_bias = 0;
  c.gyro_bias_walk = 0;
  c.gyro_scale_error = 0;
  c.accel_noise = 0;
  c.accel_vibration = 0;
  c.accel_bias = 0;
  c.accel_mount_tilt = 0;
  c.accel_scale_error = 0;
  c.accel_resolution = 0;
  return c;
}

TEST(InertialSensorsTest, GyroHasItsScaleErrorAndBias) {
  SensorConfig c = Quiet();
  c.gyro_bias = 0.05 * kDeg;
  c.gyro_scale_error = 0.02;
  InertialSensors s(c);
  EXPECT_NEAR(s.Gyro(0.01, 10 * kDeg), 1.02 * 10 * kDeg + 0.05 * kDeg, 1e-15);
}

// The bias is a random walk: over many independent hours its spread is walk·√t.
TEST(InertialSensorsTest, GyroBiasWalksAsItsDensitySays) {
  SensorConfig c = Quiet();
  c.gyro_bias_walk = 0.003 * kDeg;
  double sum2 = 0;
  constexpr int kRuns = 400;
  for (int r = 0; r < kRuns; ++r) {
    c.seed = 1000 + static_cast<std::uint64_t>(r);
    InertialSensors s(c);
    for (int k = 0; k < 10000; ++k) s.Gyro(0.01, 0.0);  // 100 s
    sum2 += s.gyro_bias() * s.gyro_bias();
  }
  const double sigma = std::sqrt(sum2 / kRuns);
  EXPECT_NEAR(sigma, 0.003 * kDeg * 10.0, 0.003 * kDeg * 10.0 * 0.1);  // ±10 %: 400 samples
}

TEST(InertialSensorsTest, AccelerometerReadsItsOffsetsTiltAndScale) {
  SensorConfig c = Quiet();
  FrameMotion m;
  m.phi = 2 * kDeg;
  InertialSensors ideal(c);
  EXPECT_NEAR(ideal.Accelerometer(m), -c.mount.gravity * std::sin(2 * kDeg), 1e-12);
  c.accel_bias = 0.2;
  c.accel_mount_tilt = 1 * kDeg;
  c.accel_scale_error = 0.02;
  c.accel_resolution = 0.001;
  InertialSensors real(c);
  // A tilted axis sees the frame's up component: at rest the tilt reads like 1° more roll.
  const double f = -c.mount.gravity * std::sin(2 * kDeg) * std::cos(kDeg) +
                   c.mount.gravity * std::cos(2 * kDeg) * std::sin(kDeg);
  EXPECT_NEAR(real.Accelerometer(m), 1.02 * f + 0.2, 0.0005 + 1e-12);
}

TEST(InertialSensorsTest, VibrationGrowsWithSpeed) {
  SensorConfig c = Quiet();
  c.accel_vibration = 0.3;
  InertialSensors s(c);
  FrameMotion m;
  m.v = 3.0;
  double sum2 = 0;
  for (int k = 0; k < 20000; ++k) {
    const double a = s.Accelerometer(m);
    sum2 += a * a;
  }
  EXPECT_NEAR(std::sqrt(sum2 / 20000), 0.9, 0.02);
}

TEST(InertialSensorsTest, ResetReplaysTheSameStream) {
  SensorConfig c;
  InertialSensors s(c);
  const double a = s.Gyro(0.01, 0.1);
  s.Gyro(0.01, 0.1);
  s.Reset();
  EXPECT_EQ(s.Gyro(0.01, 0.1), a);
}

}  // namespace
}  // namespace riderless::plant
