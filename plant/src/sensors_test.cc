#include "riderless/plant/sensors.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDt = 0.01;

SensorConfig Quiet() {
  SensorConfig c;
  c.enabled = true;
  c.adc_noise_counts = 0;
  c.gyro_noise = 0;
  c.gyro_bias = 0;
  c.gyro_bias_walk = 0;
  c.gyro_scale_error = 0;
  c.accel_noise = 0;
  c.accel_vibration = 0;
  c.accel_bias = 0;
  c.accel_mount_tilt = 0;
  c.accel_scale_error = 0;
  return c;
}

// The prototype's chain: the readings themselves (the estimator adds nothing).
SensorConfig Prototype() {
  SensorConfig c = Quiet();
  c.estimator.mode = StateEstimatorConfig::Mode::kIntegrate;
  return c;
}

TEST(SensorChainTest, EncoderQuantizesSpeedByThePulsePeriod) {
  SensorConfig c = Quiet();
  SensorChain s(c, kDt);
  const double v = 1.0;
  s.Reset(model::Vector4::Zero(), v);
  const double spacing = 2 * std::numbers::pi * c.wheel_radius / 36;  // 6.1 cm
  double worst = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * kDt;
    const PlantState m = s.Measure(k, t, model::Vector4::Zero(), v * t, v);
    worst = std::max(worst, std::abs(m.v - v));
  }
  // T_p = 61 ms counted on a 25 µs grid: within one count.
  EXPECT_LT(worst, v * 25e-6 / (spacing / v) * 1.01);
}

TEST(SensorChainTest, EncoderSpeedLagsAndFallsWhenPulsesStop) {
  SensorChain s(Quiet(), kDt);
  s.Reset(model::Vector4::Zero(), 0.5);
  double distance = 0;
  PlantState m;
  for (int k = 0; k < 200; ++k) {
    const double t = k * kDt;
    const double v = t < 0.5 ? 0.5 : 0.0;  // stops at 0.5 s
    m = s.Measure(k, t, model::Vector4::Zero(), distance, v);
    distance += v * kDt;
  }
  EXPECT_LT(m.v, 0.05);  // bounded by spacing / time since the last pulse
}

TEST(SensorChainTest, PotentiometerResolutionAndRange) {
  SensorConfig c = Prototype();
  SensorChain s(c, kDt);
  s.Reset(model::Vector4::Zero(), 1.0);
  const double lsb = (c.adc_v_max - c.adc_v_min) / 4095.0 / (0.9 / (60 * kDeg));  // rad per count
  for (double delta : {0.0, 1.234 * kDeg, -7.7 * kDeg, 25 * kDeg}) {
    const PlantState m = s.Measure(0, 0, model::Vector4(0, delta, 0, 0), 0, 1.0);
    EXPECT_LE(std::abs(m.delta - delta), 0.5 * lsb + 1e-12) << delta;
  }
  const PlantState end = s.Measure(1, kDt, model::Vector4(0, 40 * kDeg, 0, 0), 0.01, 1.0);
  EXPECT_NEAR(end.delta, 30 * kDeg, lsb);  // the pot's range ends at ±30°
}

// Issue 29: what the prototype's chain does with a gyro bias (the estimator's answer to it is
// in state_estimator_test.cc and sensor_closed_loop_test.cc).
TEST(SensorChainTest, GyroBiasMakesThePrototypesRollEstimateDrift) {
  SensorConfig c = Prototype();
  c.gyro_bias = 0.05 * kDeg;
  SensorChain s(c, kDt);
  s.Reset(model::Vector4(2 * kDeg, 0, 0, 0), 1.0);
  PlantState m;
  for (int k = 0; k <= 1000; ++k)
    m = s.Measure(k, k * kDt, model::Vector4(2 * kDeg, 0, 0, 0), k * kDt, 1.0);
  EXPECT_NEAR(m.phi, 2 * kDeg + 0.05 * kDeg * 10.0, 1e-9);
  EXPECT_NEAR(m.phi_dot, 0.05 * kDeg, 1e-12);
}

TEST(SensorChainTest, SteerRateByFilteredDifferentiation) {
  SensorChain s(Prototype(), kDt);
  s.Reset(model::Vector4::Zero(), 1.0);
  const double rate = 10 * kDeg;  // rad/s ramp
  PlantState m;
  for (int k = 0; k < 100; ++k)
    m = s.Measure(k, k * kDt, model::Vector4(0, rate * k * kDt, 0, rate), k * kDt, 1.0);
  EXPECT_NEAR(m.delta_dot, rate, 0.03 * rate);  // quantization ripple, after 1 s ≫ τ
}

// The estimator's chain: held still first (the bias and the accelerometer's offset), then
// rolling it tracks the same ramp with its observer, and the roll stays where it is though
// the gyro is biased.
TEST(SensorChainTest, TheEstimatorsChainHoldsTheRollAndTracksTheSteerRate) {
  SensorConfig c = Quiet();
  c.gyro_bias = 0.5 * kDeg;  // ten times the default: 5° in 10 s if integrated
  c.accel_bias = 0.2;
  c.accel_mount_tilt = 1 * kDeg;
  SensorChain s(c, kDt);
  const model::Vector4 x0(2 * kDeg, 0, 0, 0);
  s.Reset(x0, 1.0);
  EXPECT_EQ(s.estimator().hold_samples(), 100u);  // hold_s = 1 s
  EXPECT_NEAR(s.estimator().estimate().gyro_bias, 0.5 * kDeg, 1e-9);
  const double rate = 10 * kDeg;  // for 2 s, then held at 20°
  PlantState m;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * kDt;
    const bool ramp = t < 2.0;
    m = s.Measure(k, t, model::Vector4(2 * kDeg, ramp ? rate * t : 2 * rate, 0, ramp ? rate : 0), t, 1.0);
    if (k == 150) {
      EXPECT_NEAR(m.delta_dot, rate, 0.02 * rate);
    }
  }
  EXPECT_NEAR(m.delta_dot, 0.0, 0.02 * rate);
  // The steer turns the bicycle (a_y ≈ 0.33 m/s², as a 2° lean would read), which the
  // estimator takes out of the accelerometer; the bias found at the hold stays found.
  EXPECT_NEAR(m.phi, 2 * kDeg, 0.1 * kDeg);
}

TEST(SensorChainTest, SpeedScaleReadsTheSpeedThatMuchHigh) {
  SensorConfig c = Quiet();
  c.speed_scale = 1.1;
  SensorChain s(c, kDt);
  const double v = 2.0;
  s.Reset(model::Vector4::Zero(), v);
  PlantState m;
  for (int k = 0; k < 300; ++k) m = s.Measure(k, k * kDt, model::Vector4::Zero(), v * k * kDt, v);
  EXPECT_NEAR(m.v, 1.1 * v, 1.1 * v * 0.002);  // the 25 µs grid on a 30 ms pulse period
}

TEST(SensorChainTest, SeededAndReproducible) {
  auto run = [](std::uint64_t seed) {
    SensorConfig c;
    c.enabled = true;
    c.seed = seed;
    SensorChain s(c, kDt);
    s.Reset(model::Vector4::Zero(), 1.0);
    double sum = 0;
    for (int k = 0; k < 100; ++k)
      sum += s.Measure(k, k * kDt, model::Vector4(0.01, 0.02, 0.1, 0.2), k * kDt, 1.0).phi_dot;
    return sum;
  };
  EXPECT_EQ(run(7), run(7));
  EXPECT_NE(run(7), run(8));
}

TEST(SensorChainTest, RejectsBadConfig) {
  SensorConfig c;
  c.encoder_plates = 0;
  EXPECT_THROW(SensorChain(c, kDt), std::invalid_argument);
  c = {};
  c.adc_v_max = c.adc_v_min;
  EXPECT_THROW(SensorChain(c, kDt), std::invalid_argument);
  c = {};
  c.speed_scale = 0.1;
  EXPECT_THROW(SensorChain(c, kDt), std::invalid_argument);
  c = {};
  c.adc_v_max = c.adc_v_min;
  try {
    SensorChain(c, kDt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("adc_v_max"), std::string::npos);
  }
}

}  // namespace
}  // namespace riderless::plant
