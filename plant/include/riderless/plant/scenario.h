#pragma once

/// @file
/// A run of the simulated bicycle: initial state, speed profile, roll-torque disturbances,
/// duration, fall angle, with or without the controller. The paper's three experiments are
/// built in (`paper-uncontrolled`, `paper-controlled`, `paper-slap`); users describe their own
/// in a JSON scenario file (format in plant/README.md).

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "riderless/model/lpv_model.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/roll_disturbance.h"
#include "riderless/plant/speed_profile.h"

namespace riderless::plant {

struct Scenario {
  std::string name;
  std::string description;
  /// Model spec ("paper", "benchmark" or a parameter file) if the scenario names one; the
  /// command line's --model overrides it. Default: "paper".
  std::optional<std::string> model;
  model::Vector4 x0 = model::Vector4::Zero();  ///< [φ, δ, φ̇, δ̇] at t = 0, rad and rad/s
  SpeedProfile speed = SpeedProfile::Constant(0.0);
  std::vector<RollTorquePulse> disturbances;
  double duration = 10.5;                ///< s (the paper's runs end at the end of the room)
  double fall_angle = kDefaultFallAngle;  ///< rad
  bool controlled = true;                ///< false: no controller (zero steering torque)
  std::optional<double> torque_limit;    ///< N·m; default: the simulator's 1.5
};

/// The built-in scenario names.
std::vector<std::string> NamedScenarioNames();

/// A built-in scenario. Throws std::invalid_argument listing the names if `name` is unknown.
Scenario NamedScenario(const std::string& name);

/// Parses a scenario file's text. `origin` (the path) starts every error message and
/// `base_dir` resolves a relative speed-profile file. Throws std::invalid_argument naming the
/// origin, the key (e.g. "disturbances[1].duration_s") and what was expected.
/// The largest scenario file accepted (plant/README.md, "Limits"); also nesting depth 8,
/// 10 000 array elements (speed points, pulses), 64 keys per object, strings of 4096 bytes.
inline constexpr std::size_t kMaxScenarioBytes = 1 << 20;

Scenario ParseScenario(const std::string& json_text, const std::string& origin,
                       const std::string& base_dir = ".");

/// Reads a scenario file. std::runtime_error if unreadable; std::invalid_argument as above.
Scenario LoadScenarioFile(const std::string& path);

/// A built-in name, else a file path.
Scenario LoadScenario(const std::string& name_or_path);

/// The simulator for `scenario` on `model`: `base` supplies dt, sensors etc.; the scenario's
/// fall angle and torque limit (if any) override it.
BicycleSimulator MakeSimulator(const Scenario& scenario, const model::LpvModel& model,
                               SimulatorConfig base = {});

}  // namespace riderless::plant
