#include "riderless/plant/board_estimator.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A version-1 frame (no accelerometer), standing still.
board::SensorFrame Still(std::uint16_t seq, double t, std::int16_t gyro, std::uint16_t pendulum) {
  board::SensorFrame f;
  f.version = 1;
  f.sequence = seq;
  f.board_time_us = static_cast<std::uint32_t>(t * 1e6);
  f.gyro = gyro;
  f.steer_adc = 1270;  // 1.55 V: straight ahead
  f.pendulum_adc = pendulum;
  return f;
}

TEST(BoardEstimatorTest, StandstillGivesTheGyroBiasAndThePendulumRoll) {
  BoardEstimator e;
  const board::Calibration cal;
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 20);  // 0.2 °/s in 0.01 °/s counts
  const double pendulum_v = cal.pendulum_v_zero + (-2.25 * kDeg) * cal.pendulum_v_per_rad;
  const auto pendulum = static_cast<std::uint16_t>(std::lround(cal.VoltsToAdc(pendulum_v)));
  PlantState s;
  for (int k = 0; k < 400; ++k) {
    s = e.Update(Still(static_cast<std::uint16_t>(k), k * 0.01,
                       static_cast<std::int16_t>(std::lround(5 + noise(rng))), pendulum));
  }
  EXPECT_TRUE(e.standstill());
  EXPECT_NEAR(e.gyro_bias(), 0.05 * kDeg, 0.015 * kDeg);  // 5 counts = 0.05 °/s, noise / √400
  EXPECT_NEAR(s.phi, -2.25 * kDeg, 0.03 * kDeg);          // the ADC's 0.03° step
  EXPECT_EQ(s.v, 0.0);
  EXPECT_NEAR(s.delta, 0.0, 0.1 * kDeg);
}

TEST(BoardEstimatorTest, MovingItIntegratesTheCorrectedGyroOverTheBoardsTimeSteps) {
  BoardEstimator e;
  for (int k = 0; k < 100; ++k) e.Update(Still(static_cast<std::uint16_t>(k), k * 0.01, 5, 2048));
  const double phi0 = e.pendulum_roll();
  // Rolling at 1.7 m/s (a pulse every 36 ms) with a true roll rate of 1 °/s (100 counts + 5 bias),
  // every third frame lost: the roll still grows by 1 °/s of board time.
  PlantState s;
  int n = 0;
  for (int k = 100; k < 400; ++k) {
    if (k % 3 == 0) continue;
    board::SensorFrame f = Still(static_cast<std::uint16_t>(k), k * 0.01, 105, 2048);
    f.wheel_pulses = static_cast<std::uint32_t>(k);
    f.pulse_period_us = 36'000;
    f.since_pulse_us = 10'000;
    s = e.Update(f);
    ++n;
  }
  EXPECT_FALSE(e.standstill());
  EXPECT_NEAR(s.v, 2 * M_PI * 0.35 / 36 / 0.036, 1e-9);
  EXPECT_NEAR(s.phi_dot, 1.0 * kDeg, 1e-12);  // no accelerometer: the bias stays as found
  // From the first moving frame (t = 1.00, half a step) to the last (t = 3.98; 3.99 was lost),
  // less the filter's lag taking up the rate at the start (a few periods).
  EXPECT_NEAR(s.phi - phi0, 1.0 * kDeg * (3.98 - 1.00 + 0.005), 0.02 * kDeg);
  EXPECT_EQ(s.period, 398u);  // from the sequence: the gaps stay gaps
  EXPECT_NEAR(s.t, 3.98, 1e-9);
}

// The gateway does not read the line during the bus handshake (half a second, the bicycle
// held): the first frame after it may already be rolling. The bicycle was held at the last
// frame seen, so the roll moves by at most one period's worth of that first rate, not the
// gap's (0.5 s of one noisy sample was a 0.1° error in the start roll).
TEST(BoardEstimatorTest, LeavingAStandstillAfterUnreadFramesIntegratesOnePeriodAtMost) {
  BoardEstimator e;
  for (int k = 0; k < 100; ++k) e.Update(Still(static_cast<std::uint16_t>(k), k * 0.01, 5, 2048));
  const double phi0 = e.pendulum_roll();
  board::SensorFrame f = Still(150, 1.49, 505, 2048);  // 5 °/s: the slap's first sample
  f.wheel_pulses = 1;
  f.pulse_period_us = 36'000;
  f.since_pulse_us = 0;
  const PlantState s = e.Update(f);
  EXPECT_FALSE(e.standstill());
  EXPECT_NEAR(s.phi_dot, 5.0 * kDeg, 1e-12);
  EXPECT_GT(s.phi - phi0, 0.0);
  EXPECT_LE(s.phi - phi0, 5.0 * kDeg * 0.01);  // one period of this rate at most
  EXPECT_NEAR(s.t, 1.49, 1e-9);  // the board's clock still counts the whole gap
}

// A version-2 board: the accelerometer finds a bias that changed after the standstill (the
// gyro warming up), where the gyro alone would integrate it into the roll.
TEST(BoardEstimatorTest, WithTheAccelerometerABiasThatMovesLeavesTheRollAlone) {
  const board::Calibration cal;
  for (const int version : {1, 2}) {
    BoardEstimator e;
    const double roll = 1.0 * kDeg;  // held, and rolling, at 1°
    const auto pendulum = static_cast<std::uint16_t>(std::lround(
        cal.VoltsToAdc(cal.pendulum_v_zero + roll * cal.pendulum_v_per_rad)));
    const auto accel = static_cast<std::int16_t>(std::lround(-9.81 * std::sin(roll) / 0.001));
    PlantState s;
    for (int k = 0; k < 6000; ++k) {
      board::SensorFrame f = Still(static_cast<std::uint16_t>(k), k * 0.01, 5, pendulum);
      f.version = static_cast<std::uint8_t>(version);
      f.accel_lat = accel;
      if (k >= 100) {  // released at 1 s; from 2 s the bias is 0.5 °/s, not 0.05
        f.wheel_pulses = static_cast<std::uint32_t>(k);
        f.pulse_period_us = 61'000;
        f.since_pulse_us = 10'000;
        if (k >= 200) f.gyro = 50;
      }
      s = e.Update(f);
    }
    if (version == 1) {
      EXPECT_GT(std::abs(s.phi - roll), 20 * kDeg);  // 0.45 °/s for 58 s
    } else {
      EXPECT_NEAR(s.phi, roll, 0.05 * kDeg);
      EXPECT_NEAR(e.state_estimator().estimate().gyro_bias, 0.5 * kDeg, 0.05 * kDeg);
      EXPECT_NEAR(e.gyro_bias(), 0.05 * kDeg, 1e-9);  // what the standstill found
      EXPECT_GT(e.state_estimator().accel_used(), 5000u);
    }
    EXPECT_EQ(e.board_version(), version);
  }
}

TEST(BoardEstimatorTest, ClockAndSequenceWrapAndGoingBackIsAFault) {
  BoardEstimator e;
  board::SensorFrame f = Still(0xFFFF, 0, 0, 2048);
  f.board_time_us = 0xFFFFD8F0u;  // 10 ms before the 32-bit wrap
  e.Update(f);
  f.sequence = 0;
  f.board_time_us = 0;
  PlantState s = e.Update(f);
  EXPECT_NEAR(s.t, 0.01, 1e-9);
  EXPECT_EQ(s.period, 1u);
  f.board_time_us = 0;  // the same time again
  f.sequence = 1;
  s = e.Update(f);
  EXPECT_EQ(e.time_faults(), 1u);
  EXPECT_NEAR(s.t, 0.01, 1e-9);
}

TEST(BoardEstimatorTest, SpeedFallsWhenPulsesStop) {
  BoardEstimator e;
  board::SensorFrame f = Still(1, 0, 0, 2048);
  f.pulse_period_us = 60'000;
  f.since_pulse_us = 300'000;  // the wheel slowed: bounded by spacing / time since the pulse
  const PlantState s = e.Update(f);
  EXPECT_NEAR(s.v, 2 * M_PI * 0.35 / 36 / 0.3, 1e-9);
  f.sequence = 2;
  f.board_time_us = 10'000;
  f.since_pulse_us = 600'000;
  EXPECT_EQ(e.Update(f).v, 0.0);  // 0.5 s without a pulse: standing still
  EXPECT_TRUE(e.standstill());
}

}  // namespace
}  // namespace riderless::plant
