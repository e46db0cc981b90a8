#include "riderless/plant/state_estimator.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <Eigen/Eigenvalues>

#include "riderless/model/require.h"

namespace riderless::plant {
namespace {

void Require(bool ok, const char* name, double value, const char* expected) {
  model::Require(ok, "StateEstimatorConfig.", name, value, expected);
}

// The white-jerk process noise of a triple integrator [p, ṗ, p̈] over dt, density q.
Eigen::Matrix3d JerkNoise(double q, double dt) {
  const double d2 = dt * dt, d3 = d2 * dt, d4 = d3 * dt, d5 = d4 * dt;
  Eigen::Matrix3d m;
  m << d5 / 20, d4 / 8, d3 / 6,  //
      d4 / 8, d3 / 3, d2 / 2,    //
      d3 / 6, d2 / 2, dt;
  return q * m;
}

Eigen::Matrix3d TripleIntegrator(double dt) {
  Eigen::Matrix3d f;
  f << 1, dt, 0.5 * dt * dt, 0, 1, dt, 0, 0, 1;
  return f;
}

// One scalar measurement z = h·x + n (var r), Joseph form (valid for any gain, so also
// for the gain with entries zeroed that keeps a state out of the update). Returns false if
// the innovation's variance is not positive.
template <int N>
bool ScalarUpdate(Eigen::Matrix<double, N, 1>& x, Eigen::Matrix<double, N, N>& p,
                  const Eigen::Matrix<double, 1, N>& h, double innovation, double r,
                  int frozen = -1) {
  const double s = (h * p * h.transpose())(0, 0) + r;
  if (!(s > 0)) return false;
  Eigen::Matrix<double, N, 1> k = p * h.transpose() / s;
  if (frozen >= 0) k(frozen) = 0;
  x += k * innovation;
  const Eigen::Matrix<double, N, N> i_kh = Eigen::Matrix<double, N, N>::Identity() - k * h;
  p = i_kh * p * i_kh.transpose() + (k * r) * k.transpose();
  p = 0.5 * (p + p.transpose());
  return true;
}

}  // namespace

StateEstimator::StateEstimator(const StateEstimatorConfig& c) : c_(c) {
  Require(c.period > 0, "period", c.period, "> 0 s");
  Require(c.mount.wheelbase > 0, "mount.wheelbase", c.mount.wheelbase, "> 0 m");
  Require(c.mount.gravity > 0, "mount.gravity", c.mount.gravity, "> 0 m/s²");
  Require(c.gyro_noise > 0, "gyro_noise", c.gyro_noise, "> 0 rad/s");
  Require(c.gyro_bias_walk >= 0, "gyro_bias_walk", c.gyro_bias_walk, "≥ 0 rad/s/√s");
  Require(c.roll_jerk > 0, "roll_jerk", c.roll_jerk, "> 0 (rad/s³)²·s");
  Require(c.accel_noise > 0, "accel_noise", c.accel_noise, "> 0 m/s²");
  Require(c.accel_vibration >= 0, "accel_vibration", c.accel_vibration, "≥ 0 m/s² per m/s");
  Require(c.accel_gate >= 0, "accel_gate", c.accel_gate, "≥ 0 σ");
  Require(c.accel_gate_limit >= 0, "accel_gate_limit", c.accel_gate_limit, "≥ 0 samples");
  Require(c.initial_bias_sigma > 0, "initial_bias_sigma", c.initial_bias_sigma, "> 0 rad/s");
  Require(c.initial_roll_sigma > 0, "initial_roll_sigma", c.initial_roll_sigma, "> 0 rad");
  Require(c.pendulum_sigma > 0, "pendulum_sigma", c.pendulum_sigma, "> 0 rad");
  Require(c.steer_noise > 0, "steer_noise", c.steer_noise, "> 0 rad");
  Require(c.steer_jerk > 0, "steer_jerk", c.steer_jerk, "> 0 (rad/s³)²·s");
  Require(c.steer_rate_filter_tau >= 0, "steer_rate_filter_tau", c.steer_rate_filter_tau, "≥ 0 s");
}

void StateEstimator::Reset() { *this = StateEstimator(c_); }

StateEstimate StateEstimator::Hold(const ImuSample& s, double pendulum_roll) {
  if (!holding_) {  // a new standstill: new means
    holding_ = true;
    rolling_ = false;
    hold_n_ = hold_accel_n_ = 0;
    hold_gyro_ = hold_accel_ = hold_roll_ = 0;
  }
  if (std::isfinite(s.gyro) && std::isfinite(pendulum_roll)) {
    ++hold_n_;
    hold_gyro_ += s.gyro;
    hold_roll_ += pendulum_roll;
    if (std::isfinite(s.accel)) {
      // At rest (a_y = 0) an offset-free accelerometer reads −g·sin φ.
      ++hold_accel_n_;
      hold_accel_ += s.accel + c_.mount.gravity * std::sin(pendulum_roll);
    }
  }
  if (std::isfinite(s.steer)) {
    if (s.dt > 0 && steer_started_) PredictSteer(s.dt);
    UpdateSteer(s.steer);
  }
  const double n = static_cast<double>(std::max<std::uint64_t>(hold_n_, 1));
  x_ << hold_roll_ / n, 0, 0, hold_gyro_ / n;
  accel_offset_ = hold_accel_n_ > 0 ? hold_accel_ / static_cast<double>(hold_accel_n_) : 0.0;
  last_rate_ = 0;
  Output(s);
  out_.v = 0;
  return out_;
}

void StateEstimator::Start(double roll) {
  holding_ = false;
  hold_n_ = hold_accel_n_ = 0;
  hold_gyro_ = hold_accel_ = hold_roll_ = 0;
  StartRolling();
  x_(0) = roll;
  p_(0, 0) = c_.pendulum_sigma * c_.pendulum_sigma;
}

void StateEstimator::StartRolling() {
  rolling_ = true;
  const double g2 = c_.gyro_noise * c_.gyro_noise;
  p_.setZero();
  p_(1, 1) = g2;
  p_(2, 2) = 1.0;  // (rad/s²)²: the roll acceleration at the release is not known
  if (hold_n_ > 0) {
    const double n = static_cast<double>(hold_n_);
    const double hold_s = n * c_.period;
    x_ << hold_roll_ / n, 0, 0, hold_gyro_ / n;
    p_(0, 0) = c_.pendulum_sigma * c_.pendulum_sigma;
    // The mean of the bias over the hold, and its walk since (a third of the hold's, on average).
    p_(3, 3) = g2 / n + c_.gyro_bias_walk * c_.gyro_bias_walk * hold_s / 3 + 1e-12;
  } else {
    x_.setZero();
    accel_offset_ = 0;
    p_(0, 0) = c_.initial_roll_sigma * c_.initial_roll_sigma;
    p_(3, 3) = c_.initial_bias_sigma * c_.initial_bias_sigma;
  }
  holding_ = false;
  last_rate_ = 0;
  gated_run_ = 0;
}

void StateEstimator::PredictRoll(double dt) {
  Mat4 f = Mat4::Identity();
  f.topLeftCorner<3, 3>() = TripleIntegrator(dt);
  Mat4 q = Mat4::Zero();
  q.topLeftCorner<3, 3>() = JerkNoise(c_.roll_jerk, dt);
  q(3, 3) = c_.gyro_bias_walk * c_.gyro_bias_walk * dt;
  x_ = f * x_;
  p_ = f * p_ * f.transpose() + q;
}

void StateEstimator::PredictSteer(double dt) {
  const Mat3 f = TripleIntegrator(dt);
  s_ = f * s_;
  ps_ = f * ps_ * f.transpose() + JerkNoise(c_.steer_jerk, dt);
}

void StateEstimator::UpdateSteer(double steer) {
  if (!steer_started_) {
    steer_started_ = true;
    s_ << steer, 0, 0;
    ps_.setZero();
    ps_.diagonal() << c_.steer_noise * c_.steer_noise, 1.0, 100.0;  // rad², (rad/s)², (rad/s²)²
    return;
  }
  const Eigen::Matrix<double, 1, 3> h(1, 0, 0);
  ScalarUpdate<3>(s_, ps_, h, steer - s_(0), c_.steer_noise * c_.steer_noise);
}

// Without an accelerometer this sample the bias is not observable: it is held out of the
// update (its gain zeroed), so the gyro alone never moves it.
void StateEstimator::UpdateGyro(double gyro, bool freeze_bias) {
  const Eigen::Matrix<double, 1, 4> h(0, 1, 0, 1);
  ScalarUpdate<4>(x_, p_, h, gyro - x_(1) - x_(3), c_.gyro_noise * c_.gyro_noise,
                  freeze_bias ? 3 : -1);
}

void StateEstimator::UpdateAccel(double accel, double v) {
  const ImuMount& m = c_.mount;
  FrameMotion fm;
  fm.delta = s_(0);
  fm.delta_dot = s_(1);
  fm.delta_ddot = s_(2);
  fm.v = v;
  const double phi = x_(0);
  const double a_y = SteerLateralAcceleration(m, fm) + m.height * x_(2);
  const double predicted = a_y * std::cos(phi) - m.gravity * std::sin(phi) + accel_offset_;
  const Eigen::Matrix<double, 1, 4> h(-a_y * std::sin(phi) - m.gravity * std::cos(phi), 0,
                                      m.height * std::cos(phi), 0);
  const double vib = c_.accel_vibration * std::abs(v);
  const double r = c_.accel_noise * c_.accel_noise + vib * vib;
  const double innovation = accel - predicted;
  const double s = (h * p_ * h.transpose())(0, 0) + r;
  if (c_.accel_gate > 0 && innovation * innovation > c_.accel_gate * c_.accel_gate * s &&
      gated_run_ < c_.accel_gate_limit) {
    ++gated_run_;
    ++accel_gated_;
    return;
  }
  gated_run_ = 0;
  if (ScalarUpdate<4>(x_, p_, h, innovation, r)) ++accel_used_;
}

void StateEstimator::Integrate(const ImuSample& s) {
  const double bias = x_(3);
  if (std::isfinite(s.gyro)) {
    const double rate = s.gyro - bias;
    if (s.dt > 0) x_(0) += 0.5 * (rate + last_rate_) * s.dt;
    last_rate_ = rate;
    x_(1) = rate;
  }
  if (std::isfinite(s.steer)) {
    if (steer_started_ && s.dt > 0) {
      const double raw = (s.steer - last_steer_) / s.dt;
      const double a = c_.steer_rate_filter_tau > 0 ? std::exp(-s.dt / c_.steer_rate_filter_tau) : 0.0;
      steer_rate_ = a * steer_rate_ + (1.0 - a) * raw;
    }
    steer_started_ = true;
    last_steer_ = s.steer;
    s_ << s.steer, steer_rate_, 0;
  }
}

StateEstimate StateEstimator::Update(const ImuSample& s) {
  if (!rolling_) StartRolling();
  if (c_.mode == StateEstimatorConfig::Mode::kIntegrate) {
    Integrate(s);
  } else if (s.dt > 0) {  // no time passed: a replayed or out-of-order sample changes nothing
    PredictRoll(s.dt);
    if (steer_started_) PredictSteer(s.dt);
    if (std::isfinite(s.steer)) UpdateSteer(s.steer);
    const bool accel = std::isfinite(s.accel);
    if (std::isfinite(s.gyro)) UpdateGyro(s.gyro, !accel);
    if (accel) UpdateAccel(s.accel, s.v);
  }
  Output(s);
  return out_;
}

void StateEstimator::Output(const ImuSample& s) {
  out_.phi = x_(0);
  out_.gyro_bias = x_(3);
  // The corrected gyro, not the filter's ω̂: no lag added to the rate the controller damps with.
  out_.phi_dot = std::isfinite(s.gyro) ? s.gyro - x_(3) : x_(1);
  out_.delta = s_(0);
  out_.delta_dot = s_(1);
  out_.v = s.v;
  out_.phi_sigma = std::sqrt(std::max(0.0, p_(0, 0)));
  out_.bias_sigma = std::sqrt(std::max(0.0, p_(3, 3)));
}

StateEstimator::SteadyState StateEstimator::SteadyStateAt(double v) const {
  StateEstimator e(c_);
  e.StartRolling();
  const double dt = c_.period;
  const Eigen::Matrix<double, 1, 4> hg(0, 1, 0, 1);
  const Eigen::Matrix<double, 1, 4> ha(-c_.mount.gravity, 0, c_.mount.height, 0);
  const double vib = c_.accel_vibration * std::abs(v);
  const double ra = c_.accel_noise * c_.accel_noise + vib * vib;
  const double rg = c_.gyro_noise * c_.gyro_noise;
  Mat4 f = Mat4::Identity();
  f.topLeftCorner<3, 3>() = TripleIntegrator(dt);
  Mat4 q = Mat4::Zero();
  q.topLeftCorner<3, 3>() = JerkNoise(c_.roll_jerk, dt);
  q(3, 3) = c_.gyro_bias_walk * c_.gyro_bias_walk * dt;
  Mat4 p = e.p_;
  Vec4 kg = Vec4::Zero(), ka = Vec4::Zero();
  for (int i = 0; i < 200000; ++i) {
    p = f * p * f.transpose() + q;
    kg = p * hg.transpose() / ((hg * p * hg.transpose())(0, 0) + rg);
    p = (Mat4::Identity() - kg * hg) * p;
    ka = p * ha.transpose() / ((ha * p * ha.transpose())(0, 0) + ra);
    const Mat4 next = (Mat4::Identity() - ka * ha) * p;
    const double change = (next - p).norm() / p.norm();
    p = 0.5 * (next + next.transpose());
    if (change < 1e-13 && i > 1000) break;
  }
  const Mat4 phi = (Mat4::Identity() - ka * ha) * (Mat4::Identity() - kg * hg) * f;
  SteadyState out;
  out.k_phi = -ka(0) * c_.mount.gravity;  // per rad of roll seen by the accelerometer
  out.k_bias = -ka(3) * c_.mount.gravity;
  out.spectral_radius = phi.eigenvalues().cwiseAbs().maxCoeff();
  return out;
}

}  // namespace riderless::plant
