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

CommandStatus BicycleSimulator::write(double u) {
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
  return status_;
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
  const double u = std::clamp(last_valid_, -config_.torque_limit, config_.torque_limit);
  if (std::abs(last_valid_) > config_.torque_limit) ++saturated_periods_;
  const double t_phi = roll_.MeanOver(t0, t1);

  last_.period = k_;
  last_.t = t0;
  for (int i = 0; i < 4; ++i) last_.x[i] = x_(i);
  last_.v = v0;
  last_.u_cmd = u_cmd_;
  last_.u_applied = u;
  last_.t_phi = t_phi;
  last_.status = status_;
  last_.saturated = std::abs(last_valid_) > config_.torque_limit;

  x_ = zoh_.Ad * x_ + zoh_.Bd * u + zoh_.Ed * t_phi;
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
