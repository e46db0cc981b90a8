#pragma once

/// @file
/// The simulated bicycle behind the Plant interface: the LPV model integrated exactly over
/// each period (zero-order hold on the steering torque and the period-mean roll torque),
/// at the speed the profile gives at the period's midpoint. A command that arrives part-way
/// through the period (write_at) splits the hold exactly: the previous torque until its
/// arrival, the new one after.

#include <array>
#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

#include "riderless/model/discretize.h"
#include "riderless/model/lpv_model.h"
#include "riderless/plant/plant_interface.h"
#include "riderless/plant/roll_disturbance.h"
#include "riderless/plant/sensors.h"
#include "riderless/plant/speed_profile.h"

namespace riderless::plant {

/// The default fall angle (rad): 30°. See plant/README.md: past the paper's last recorded
/// ~20° before its uncontrolled bicycle fell, below the 40° the paper designed its sensors
/// for, and where the small-angle model is still within ~5 % (sin 30° = 0.5 vs 0.524).
inline constexpr double kDefaultFallAngle = 30.0 * std::numbers::pi / 180.0;

struct SimulatorConfig {
  double dt = 0.01;            ///< period, s (the prototype's controller update interval)
  double torque_limit = 1.5;   ///< actuator saturation, ±N·m (the paper's servo)
  /// |u| beyond this (N·m) is not a torque anyone meant: rejected, not clamped.
  double plausible_torque = 100.0;
  double fall_angle = kDefaultFallAngle;  ///< |φ| ≥ this ends the run as fallen, rad
  /// Speed at which A(v) is frozen over a period: the midpoint speed (default) makes the
  /// frozen exponential match the time-varying system to second order; the start speed is
  /// first order. See plant/README.md.
  enum class SpeedSampling { kMidpoint, kStart } speed_sampling = SpeedSampling::kMidpoint;
  SensorConfig sensors;  ///< off by default
};

class BicycleSimulator final : public Plant {
 public:
  /// Throws std::invalid_argument naming the setting if the config is out of range (dt ≤ 0,
  /// torque_limit ≤ 0, plausible_torque < torque_limit, fall_angle not in (0, π/2], a
  /// non-finite initial state).
  BicycleSimulator(model::LpvModel model, SpeedProfile speed, RollDisturbance roll,
                   const model::Vector4& x0, const SimulatorConfig& config = {});

  // Plant. All real-time safe: no allocation, no locks, no I/O.
  PlantState read() override { return measured_; }
  CommandStatus write(double steer_torque) override { return write_at(steer_torque, 0.0); }
  CommandStatus write_at(double steer_torque, double delay_s) override;
  void advance() override;
  double period() const override { return config_.dt; }
  std::string_view name() const override { return name_; }

  /// True state [φ, δ, φ̇, δ̇] at t().
  const model::Vector4& x() const { return x_; }
  double t() const { return t_; }
  /// True speed at t().
  double v() const { return speed_.At(t_); }
  bool fallen() const { return fallen_; }
  /// Distance rolled since t = 0, m (what a wheel encoder counts).
  double distance() const { return distance_; }
  /// The true motion at t() for sensors: the state, its derivative under the torques of
  /// the period just ended, the speed and its slope, the distance. Real-time safe.
  TrueMotion motion() const;
  std::uint64_t periods() const { return k_; }
  const PeriodRecord& last_period() const override { return last_; }
  /// Commands rejected (non-finite or |u| > plausible_torque) and how many bursts of
  /// consecutive rejections; saturated periods.
  std::uint64_t rejected_commands() const { return rejected_; }
  std::uint64_t rejected_bursts() const { return rejected_bursts_; }
  std::uint64_t saturated_periods() const { return saturated_periods_; }
  /// The torque that holds when a command is rejected or missing: the last valid one (before
  /// saturation), 0 before the first valid command.
  double last_valid_torque() const { return last_valid_; }

  const model::LpvModel& model() const { return model_; }
  const SpeedProfile& speed_profile() const { return speed_; }
  const SimulatorConfig& config() const { return config_; }
  /// The sensor chain (null when the sensors are off): its estimator and parts, for tests
  /// and diagnostics.
  const SensorChain* sensors() const { return sensors_ ? &*sensors_ : nullptr; }

 private:
  void UpdateMeasurement();
  /// The forced response of this period's torque changes after its start, added to x_.
  void AddSwitches(double v_zoh, double u0);

  /// A torque that arrived `at` s into the current period (as written: clamped in advance()).
  struct Switch {
    double at;
    double u;
  };
  /// More changes in one period than this: the newest replaces the last (far beyond any
  /// command stream; a flood of frames on the emulated board at most).
  static constexpr int kMaxSwitches = 16;

  model::LpvModel model_;
  SpeedProfile speed_;
  RollDisturbance roll_;
  SimulatorConfig config_;
  std::string name_;
  std::optional<SensorChain> sensors_;

  model::Vector4 x_;
  double t_ = 0.0;
  std::uint64_t k_ = 0;
  double distance_ = 0.0;
  bool fallen_ = false;

  double u_cmd_ = 0.0;
  double last_valid_ = 0.0;
  double u_start_ = 0.0;  // the valid torque held at the current period's start
  std::array<Switch, kMaxSwitches> switches_{};  // this period's, by increasing `at`
  int n_switches_ = 0;
  CommandStatus status_ = CommandStatus::kApplied;
  bool in_rejected_burst_ = false;
  std::uint64_t rejected_ = 0, rejected_bursts_ = 0, saturated_periods_ = 0;

  model::DiscreteModel zoh_;
  model::DiscreteModel part_;  // scratch: the hold over the rest of the period after a change
  double zoh_speed_ = -1.0;  // speed zoh_ was computed for; < 0: none yet
  PlantState measured_;
  PeriodRecord last_;
};

}  // namespace riderless::plant
