#include "riderless/plant/state_estimator.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "alloc_counter.h"

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDt = 0.01;

// A roll and steer motion with its exact sensor readings (no noise unless asked): the roll
// swinging about a mean, straight ahead unless `turn`.
struct Truth {
  double mean = 0.5 * kDeg, swing = 1.0 * kDeg, w = 2.0;
  double v = 2.0;
  ImuMount mount;
  double phi(double t) const { return mean + swing * std::sin(w * t); }
  double phi_dot(double t) const { return swing * w * std::cos(w * t); }
  double phi_ddot(double t) const { return -swing * w * w * std::sin(w * t); }
  ImuSample At(double t, double dt, double bias) const {
    ImuSample s;
    s.dt = dt;
    s.gyro = phi_dot(t) + bias;
    FrameMotion m;
    m.phi = phi(t);
    m.phi_ddot = phi_ddot(t);
    m.v = v;
    s.accel = LateralSpecificForce(mount, m);
    s.steer = 0;
    s.v = v;
    return s;
  }
};

TEST(StateEstimatorTest, RejectsBadSettingsNamingThem) {
  StateEstimatorConfig c;
  c.gyro_noise = 0;
  try {
    StateEstimator e(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gyro_noise"), std::string::npos) << e.what();
  }
  c = {};
  c.period = -1;
  EXPECT_THROW(StateEstimator{c}, std::invalid_argument);
}

// The filter's error dynamics are stable at every speed (the steady-state error transition
// has spectral radius < 1): [φ, b] is observable from the accelerometer and the gyro.
TEST(StateEstimatorTest, TheSteadyStateFilterIsStableAtEverySpeed) {
  const StateEstimator e;
  for (const double v : {0.0, 0.5, 1.0, 3.0, 5.0}) {
    const auto ss = e.SteadyStateAt(v);
    std::printf("v %.1f m/s: accelerometer gains per sample k_phi %.5f, k_bias %.6f 1/s; "
                "spectral radius %.6f\n", v, ss.k_phi, ss.k_bias, ss.spectral_radius);
    EXPECT_LT(ss.spectral_radius, 1.0) << v;
    EXPECT_GT(ss.k_phi, 0.0) << v;
    EXPECT_LT(ss.k_bias, 0.0) << v;  // a roll read too high means the bias was taken too low
  }
}

// A constant bias, never seen at a standstill: it is found, and leaves no roll error.
TEST(StateEstimatorTest, AConstantBiasLeavesNoRollError) {
  StateEstimator e;
  const Truth truth;
  const double bias = 1.0 * kDeg;  // 10 °/s of drift a minute if integrated
  e.Start(truth.phi(0));
  StateEstimate s;
  for (int k = 1; k <= 12000; ++k) s = e.Update(truth.At(k * kDt, kDt, bias));
  EXPECT_NEAR(s.gyro_bias, bias, 1e-4 * kDeg);
  EXPECT_NEAR(s.phi, truth.phi(120.0), 1e-3 * kDeg);
  EXPECT_NEAR(s.phi_dot, truth.phi_dot(120.0), 1e-3 * kDeg);
}

// A bias drifting at a constant rate β (a gyro warming up) leaves a constant roll error, not
// a growing one: ≈ β / k₂ with k₂ the filter's bias gain.
TEST(StateEstimatorTest, ADriftingBiasLeavesAConstantErrorNotAGrowingOne) {
  StateEstimator e;
  const Truth truth;
  const double beta = 1.0 * kDeg / 3600;  // 1 °/s per hour
  e.Start(truth.phi(0));
  double err_100 = 0;
  StateEstimate s;
  for (int k = 1; k <= 60000; ++k) {
    const double t = k * kDt;
    s = e.Update(truth.At(t, kDt, beta * t));
    if (k == 10000) err_100 = s.phi - truth.phi(t);
  }
  const double err_600 = s.phi - truth.phi(600.0);
  std::printf("bias ramp 1 deg/s per hour: roll error %.5f deg at 100 s, %.5f deg at 600 s\n",
              err_100 / kDeg, err_600 / kDeg);
  EXPECT_LT(std::abs(err_600), 0.01 * kDeg);
  EXPECT_NEAR(err_600, err_100, 0.002 * kDeg);
  EXPECT_NEAR(s.gyro_bias, beta * 600.0, 0.005 * kDeg);
}

// A version-1 board, or the accelerometer flagged: the bias stays as found at the standstill
// (the gyro alone cannot tell it from a roll rate), the roll integrates the corrected gyro.
TEST(StateEstimatorTest, WithoutTheAccelerometerTheBiasStaysAsFoundAtStandstill) {
  StateEstimator e;
  ImuSample still;
  still.dt = kDt;
  still.gyro = 0.2 * kDeg;
  still.steer = 0;
  for (int k = 0; k < 100; ++k) e.Hold(still, 1.0 * kDeg);
  const double found = e.estimate().gyro_bias;
  EXPECT_NEAR(found, 0.2 * kDeg, 1e-12);
  EXPECT_NEAR(e.estimate().phi, 1.0 * kDeg, 1e-12);
  ImuSample rolling = still;
  rolling.gyro = 0.2 * kDeg + 1.0 * kDeg;  // rolling at 1 °/s
  StateEstimate s;
  for (int k = 0; k < 300; ++k) s = e.Update(rolling);
  EXPECT_EQ(s.gyro_bias, found);
  EXPECT_NEAR(s.phi_dot, 1.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.phi, 1.0 * kDeg + 3.0 * kDeg, 0.02 * kDeg);  // less the first periods' lag
}

// The standstill calibrates the accelerometer's offset (zero-g offset, mounting tilt)
// against the pendulum: rolling, an offset-free reading is what it then expects.
TEST(StateEstimatorTest, TheStandstillCalibratesTheAccelerometersOffset) {
  StateEstimator e;
  const double roll = -2.25 * kDeg, offset = 0.35;  // m/s²: 20 mg and a 1° tilt
  ImuSample s;
  s.dt = kDt;
  s.gyro = 0;
  s.steer = 0;
  s.accel = -9.81 * std::sin(roll) + offset;
  for (int k = 0; k < 200; ++k) e.Hold(s, roll);
  EXPECT_NEAR(e.accel_offset(), offset, 1e-12);
  StateEstimate out;
  for (int k = 0; k < 3000; ++k) out = e.Update(s);  // rolling, still at the same lean
  EXPECT_NEAR(out.phi, roll, 1e-4 * kDeg);
}

// In a steady turn the accelerometer alone reads ~0 at any lean; the centripetal term from
// the speed and the steer gives the lean back. A speed read 10 % high overstates that term
// by 21 %, an error in the lean of 0.21·atan(a_c/g).
TEST(StateEstimatorTest, InASteadyTurnTheCentripetalTermGivesTheLeanBack) {
  for (const double scale : {1.0, 1.1}) {
    StateEstimator e;
    ImuMount m;
    FrameMotion turn;
    turn.v = 3.0;
    turn.delta = 1.0 * kDeg;
    const double a_c = LateralAcceleration(m, turn);
    turn.phi = std::atan(a_c / m.gravity);  // balanced at the mount's height
    e.Start(turn.phi);
    ImuSample s;
    s.dt = kDt;
    s.gyro = 0;
    s.steer = turn.delta;
    s.v = scale * turn.v;
    s.accel = LateralSpecificForce(m, turn);
    EXPECT_NEAR(s.accel, 0.0, 1e-12);
    StateEstimate out;
    for (int k = 0; k < 20000; ++k) out = e.Update(s);
    const double expected = RollFromLateralSpecificForce(m, s.accel, scale * scale * a_c);
    EXPECT_NEAR(out.phi, expected, 1e-4 * kDeg) << scale;
    if (scale == 1.0) {
      EXPECT_NEAR(out.phi, turn.phi, 1e-4 * kDeg);
    } else {
      EXPECT_GT(out.phi - turn.phi, 0.15 * turn.phi);
    }
  }
}

// The steer rate from the quantized, noisy pot: the observer against the prototype's
// filtered difference (τ = 30 ms), on a 1.5 Hz steer swing.
TEST(StateEstimatorTest, TheSteerObserverBeatsTheFilteredDifference) {
  const double lsb = 5.0 / 4095 * (60.0 / 0.9) * kDeg;  // 0.081°: the 12-bit ADC on the pot
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.5);  // counts
  StateEstimatorConfig integrate;
  integrate.mode = StateEstimatorConfig::Mode::kIntegrate;
  StateEstimator observer, difference(integrate);
  observer.Start(0);
  difference.Start(0);
  double e_obs = 0, e_diff = 0;
  int n = 0;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kDt, w = 2 * std::numbers::pi * 1.5;
    const double delta = 3 * kDeg * std::sin(w * t), rate = 3 * kDeg * w * std::cos(w * t);
    ImuSample s;
    s.dt = k == 0 ? 0 : kDt;
    s.gyro = 0;
    s.steer = std::round(delta / lsb + noise(rng)) * lsb;
    const double a = observer.Update(s).delta_dot, b = difference.Update(s).delta_dot;
    if (k < 100) continue;
    e_obs += (a - rate) * (a - rate);
    e_diff += (b - rate) * (b - rate);
    ++n;
  }
  e_obs = std::sqrt(e_obs / n);
  e_diff = std::sqrt(e_diff / n);
  std::printf("steer rate error rms: observer %.2f deg/s, filtered difference %.2f deg/s\n",
              e_obs / kDeg, e_diff / kDeg);
  EXPECT_LT(e_obs, 0.8 * e_diff);
}

// An accelerometer spike (a pothole) is skipped by the gate; a change that persists is
// believed after all (the gate's σ grows while it skips, and it never skips more than
// accel_gate_limit samples in a row), so the gate cannot lock the filter out.
TEST(StateEstimatorTest, TheGateSkipsASpikeButNotAPersistentChange) {
  StateEstimator e;
  const Truth truth;
  e.Start(truth.phi(0));
  for (int k = 1; k <= 3000; ++k) e.Update(truth.At(k * kDt, kDt, 0));
  ImuSample spike = truth.At(30.01, kDt, 0);
  spike.accel += 30.0;
  const double before = e.estimate().phi;
  e.Update(spike);
  EXPECT_EQ(e.accel_gated(), 1u);
  EXPECT_NEAR(e.estimate().phi, before + truth.phi(30.01) - truth.phi(30.0), 0.01 * kDeg);
  const double shift = std::asin(6.0 / 9.81);  // as if leaning 38° more, for good
  double t = 30.01;
  for (int k = 0; k < 3000; ++k) {
    t += kDt;
    ImuSample s = truth.At(t, kDt, 0);
    s.accel -= 6.0;
    e.Update(s);
  }
  EXPECT_GT(e.accel_gated(), 1u);
  EXPECT_LE(e.accel_gated(), 1u + static_cast<std::uint64_t>(e.config().accel_gate_limit));
  EXPECT_GT(e.estimate().phi - truth.phi(t), 0.5 * shift);
}

// Lost frames widen the step: the filter propagates over it exactly.
TEST(StateEstimatorTest, UnevenStepsAreIntegratedOverTheirLength) {
  StateEstimator e;
  Truth truth;
  const double bias = 0.3 * kDeg;
  e.Start(truth.phi(0));
  double t = 0;
  for (int k = 1; k <= 20000; ++k) {
    const double dt = (k % 4 == 0) ? 3 * kDt : kDt;
    t += dt;
    e.Update(truth.At(t, dt, bias));
  }
  EXPECT_NEAR(e.estimate().phi, truth.phi(t), 0.002 * kDeg);
}

TEST(StateEstimatorTest, UpdateDoesNotAllocate) {
  StateEstimator e;
  const Truth truth;
  e.Start(0);
  e.Update(truth.At(kDt, kDt, 0));
  const auto before = testing::AllocationCount();
  for (int k = 2; k < 2000; ++k) e.Update(truth.At(k * kDt, kDt, 0.01));
  EXPECT_EQ(testing::AllocationCount(), before);
}

}  // namespace
}  // namespace riderless::plant
