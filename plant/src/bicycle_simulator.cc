#include "riderless/plant/bicycle_simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "riderless/model/require.h"

namespace riderless::plant {
namespace {

void Require(bool ok, const char* name, double value, const char* expected) {
  model::Require(ok, "BicycleSimulator: ", name, value, expected);
}

}  // namespace

BicycleSimulator::BicycleSimulator(model::LpvModel model, SpeedProfile speed,
                                   RollDisturbance roll, const model::Vector4& x0,
                                   const SimulatorConfig& config)
    : model_(std::move(model)),
      speed_(std::move(speed)),
      roll_(std::move(roll)),
      config_(config),
      name_("sim:" + model_.name()),
      x_(x0) {
  Require(std::isfinite(config.dt) && config.dt > 0, "dt", config.dt, "a period > 0 s");
  Require(std::isfinite(config.torque_limit) && config.torque_limit > 0, "torque_limit",
          config.torque_limit, "a positive actuator limit in N·m");
  Require(std::isfinite(config.plausible_torque) && config.plausible_torque >= config.torque_limit,
          "plausible_torque", config.plausible_torque, "≥ torque_limit (N·m)");
  Require(config.fall_angle > 0 && config.fall_angle <= std::numbers::pi / 2, "fall_angle",
          config.fall_angle, "an angle in (0, π/2] rad");
  for (int i = 0; i < 4; ++i)
    Require(std::isfinite(x0(i)), "initial state entry", x0(i), "finite numbers");
  if (config.sensors.enabled) {
    sensors_.emplace(config.sensors, config.dt);
    sensors_->Reset(x0, speed_.At(0.0));
  }
  fallen_ = std::abs(x_(0)) >= config_.fall_angle;
  UpdateMeasurement();
}

CommandStatus BicycleSimulator::write_at(double u, double delay_s) {
  u_cmd_ = u;
  if (!std::isfinite(u) || std::abs(u) > config_.plausible_torque) {
    // Never reaches the integrator: the last valid torque holds (documented in plant/README.md, "Bad commands").
    ++rejected_;
    if (!in_rejected_burst_) ++rejected_bursts_;
    in_rejected_burst_ = true;
    status_ = CommandStatus::kRejected;
    return status_;
  }
  in_rejected_burst_ = false;
  last_valid_ = u;
  status_ = std::abs(u) > config_.torque_limit ? CommandStatus::kSaturated : CommandStatus::kApplied;
  // From its arrival on it supersedes what earlier calls set (the last call wins).
  const double at = delay_s > 0 ? delay_s : 0.0;  // NaN: 0
  while (n_switches_ > 0 && switches_[n_switches_ - 1].at >= at) --n_switches_;
  if (n_switches_ == kMaxSwitches) --n_switches_;
  switches_[n_switches_++] = {at, u};
  return status_;
}

void BicycleSimulator::AddSwitches(double v_zoh, double u0) {
  // Superposition of the exact hold: x(T) = Ad x + Bd u0 + Ed T_φ + Σ Γ(T − τᵢ)(uᵢ − uᵢ₋₁),
  // Γ(h) = ∫₀ʰ e^{As} ds B, the input integral over the rest of the period after a change at
  // τᵢ — the same as integrating τ with the held torque and T − τ with the new one.
  const double dt = config_.dt;
  const double limit = config_.torque_limit;
  double u_prev = u0;
  for (int i = 0; i < n_switches_; ++i) {
    const Switch& s = switches_[i];
    if (s.at <= 0 || s.at >= dt) continue;  // at the start: in u0; at or past the end: next period's
    const double u = std::clamp(s.u, -limit, limit);
    if (u != u_prev) {
      model::DiscretizeZoh(model_, v_zoh, dt - s.at, &part_);
      x_ += part_.Bd * (u - u_prev);
    }
    u_prev = u;
  }
}

void BicycleSimulator::advance() {
  if (fallen_) return;
  const double dt = config_.dt;
  const double t0 = t_;
  const double t1 = static_cast<double>(k_ + 1) * dt;  // no accumulated rounding in t
  const double v0 = speed_.At(t0);
  const double v_zoh =
      config_.speed_sampling == SimulatorConfig::SpeedSampling::kMidpoint ? speed_.At(0.5 * (t0 + t1)) : v0;
  if (v_zoh != zoh_speed_) {  // constant speed: discretize once
    model::DiscretizeZoh(model_, v_zoh, dt, &zoh_);
    zoh_speed_ = v_zoh;
  }
  // The torques over the period: u_start_ (or a command at its start), then each change.
  const double limit = config_.torque_limit;
  const double raw0 = n_switches_ > 0 && switches_[0].at <= 0 ? switches_[0].u : u_start_;
  double raw_end = raw0, first_at = 0.0;
  bool saturated = std::abs(raw0) > limit;
  for (int i = 0; i < n_switches_; ++i) {
    const Switch& s = switches_[i];
    if (s.at <= 0 || s.at >= dt) continue;
    if (first_at == 0.0) first_at = s.at;
    raw_end = s.u;
    saturated = saturated || std::abs(s.u) > limit;
  }
  const double u0 = std::clamp(raw0, -limit, limit);
  const double u = std::clamp(raw_end, -limit, limit);
  if (saturated) ++saturated_periods_;
  const double t_phi = roll_.MeanOver(t0, t1);

  last_.period = k_;
  last_.t = t0;
  for (int i = 0; i < 4; ++i) last_.x[i] = x_(i);
  last_.v = v0;
  last_.u_cmd = u_cmd_;
  last_.u_applied = u;
  last_.u_before = u0;
  last_.command_at = first_at;
  last_.t_phi = t_phi;
  last_.status = status_;
  last_.saturated = saturated;
  if (sensors_) {  // at t0, as the state: the chain last sampled at t0
    last_.gyro_bias = sensors_->inertial().gyro_bias();
    last_.gyro_bias_estimate = sensors_->estimator().estimate().gyro_bias;
  }

  x_ = zoh_.Ad * x_ + zoh_.Bd * u0 + zoh_.Ed * t_phi;
  if (first_at > 0) AddSwitches(v_zoh, u0);
  n_switches_ = 0;
  u_start_ = last_valid_;  // the newest valid torque holds from the next period's start
  last_.phi_end = x_(0);
  const double v1 = speed_.At(t1);
  distance_ += 0.5 * (v0 + v1) * dt;
  t_ = t1;
  ++k_;
  if (std::abs(x_(0)) >= config_.fall_angle || !x_.allFinite()) fallen_ = true;
  UpdateMeasurement();
}

TrueMotion BicycleSimulator::motion() const {
  // The accelerations at the sampling instant: a sample comes before the new command, so
  // under the torques held over the period just ended (none before the first).
  TrueMotion m;
  m.x = x_;
  m.v = speed_.At(t_);
  m.v_dot = speed_.SlopeAt(t_);
  m.distance = distance_;
  const double u = k_ > 0 ? last_.u_applied : 0.0;
  const double t_phi = k_ > 0 ? last_.t_phi : 0.0;
  m.x_dot = model_.A(m.v) * x_ + model_.B() * u + model_.E() * t_phi;
  return m;
}

void BicycleSimulator::UpdateMeasurement() {
  if (sensors_) {
    measured_ = sensors_->Measure(k_, t_, motion());
  } else {
    measured_.t = t_;
    measured_.period = k_;
    measured_.phi = x_(0);
    measured_.delta = x_(1);
    measured_.phi_dot = x_(2);
    measured_.delta_dot = x_(3);
    measured_.v = speed_.At(t_);
  }
  measured_.fallen = fallen_;
}

}  // namespace riderless::plant
