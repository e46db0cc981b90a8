#include "riderless/plant/scenario.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"

namespace riderless::plant {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

// The paper's runs. See plant/README.md for where each number comes from.
constexpr double kRoomTime = 10.5;                 // s, release to the end of the room
constexpr double kUncontrolledPhi0Deg = 1.0;       // tuned: |φ| = 20° at 3.5 s (Fig. 8)
constexpr double kSlapTorque = -26.0;              // N·m ("about 26 N·m"; Fig. 13 rolls to −)
constexpr double kSlapDuration = 0.082;            // s, the one unknown: set under the tests' gain (plant/README.md)

class Json {
 public:
  Json(const json& j, std::string origin, std::string path)
      : j_(j), origin_(std::move(origin)), path_(std::move(path)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw std::invalid_argument(origin_ + ": key '" + Path(key) + "': " + what);
  }
  std::string Path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  void OnlyKeys(std::initializer_list<const char*> keys) const {
    for (const auto& [k, v] : j_.items()) {
      bool ok = k.starts_with("_");
      for (const char* allowed : keys) ok = ok || k == allowed;
      if (!ok) {
        std::string list;
        for (const char* allowed : keys) list += std::string(list.empty() ? "" : ", ") + allowed;
        throw std::invalid_argument(origin_ + ": unknown key '" + Path(k) + "'; expected one of " +
                                    list + " (keys starting with '_' are comments)");
      }
    }
  }
  bool Has(const char* key) const { return j_.contains(key); }
  const json& At(const char* key) const { return j_.at(key); }

  double Number(const char* key, const char* expected) const {
    const auto it = j_.find(key);
    if (it == j_.end()) Fail(key, std::string("missing; expected ") + expected);
    if (!it->is_number())
      Fail(key, std::string("is a JSON ") + it->type_name() + " (" + input::Describe(*it) + "); expected " + expected);
    const double x = it->get<double>();
    if (!std::isfinite(x)) Fail(key, std::string("not finite; expected ") + expected);
    return x;
  }
  std::optional<double> OptNumber(const char* key, const char* expected) const {
    if (!Has(key)) return std::nullopt;
    return Number(key, expected);
  }
  /// An angle given as base_rad or base_deg (not both), in rad.
  std::optional<double> OptAngle(const std::string& base, const char* rad_unit, const char* deg_unit) const {
    const std::string rad = base + rad_unit, deg = base + deg_unit;
    if (Has(rad.c_str()) && Has(deg.c_str()))
      Fail(rad, "given together with '" + deg + "'; expected one of the two");
    if (Has(rad.c_str())) return Number(rad.c_str(), "a number (radians)");
    if (Has(deg.c_str())) return Number(deg.c_str(), "a number (degrees)") * kDeg;
    return std::nullopt;
  }
  std::string String(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) Fail(key, "missing; expected a string");
    if (!it->is_string()) Fail(key, std::string("is a JSON ") + it->type_name() + "; expected a string");
    return it->get<std::string>();
  }
  bool Bool(const char* key, bool fallback) const {
    const auto it = j_.find(key);
    if (it == j_.end()) return fallback;
    if (!it->is_boolean()) Fail(key, std::string("is a JSON ") + it->type_name() + "; expected true or false");
    return it->get<bool>();
  }
  Json Object(const char* key) const {
    const auto it = j_.find(key);
    if (it == j_.end()) Fail(key, "missing; expected an object");
    if (!it->is_object()) Fail(key, std::string("is a JSON ") + it->type_name() + "; expected an object");
    return Json(*it, origin_, Path(key));
  }
  const std::string& origin() const { return origin_; }
  const std::string& path() const { return path_; }

 private:
  const json& j_;
  std::string origin_;
  std::string path_;
};

SpeedProfile ParseSpeed(const Json& s, double rho, const std::string& base_dir) {
  const std::string type = s.String("type");
  const std::string where = s.origin() + ": '" + s.path() + "'";
  if (type == "constant") {
    s.OnlyKeys({"type", "v"});
    return SpeedProfile({{0.0, s.Number("v", "a speed in m/s")}}, rho, where);
  }
  if (type == "coasting") {
    s.OnlyKeys({"type", "v0", "v1", "duration_s"});
    const double v0 = s.Number("v0", "the release speed in m/s");
    const double v1 = s.Number("v1", "the final speed in m/s");
    const double d = s.Number("duration_s", "the coasting time in s");
    if (!(d > 0)) s.Fail("duration_s", "expected a positive number of seconds");
    return SpeedProfile({{0.0, v0}, {d, v1}}, rho, where);
  }
  if (type == "points") {
    s.OnlyKeys({"type", "points"});
    if (!s.Has("points") || !s.At("points").is_array())
      s.Fail("points", "expected an array of [t, v] pairs");
    std::vector<SpeedPoint> pts;
    int i = 0;
    for (const json& p : s.At("points")) {
      if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
        s.Fail("points[" + std::to_string(i) + "]", "is " + input::Describe(p) + "; expected [t_s, v_m_s]");
      pts.push_back({p[0].get<double>(), p[1].get<double>()});
      ++i;
    }
    return SpeedProfile(std::move(pts), rho, where);
  }
  if (type == "file") {
    s.OnlyKeys({"type", "path"});
    std::filesystem::path path = s.String("path");
    if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
    return SpeedProfile::FromCsvFile(path.string(), rho);
  }
  s.Fail("type", "is \"" + type + "\"; expected \"constant\", \"coasting\", \"points\" or \"file\"");
}

}  // namespace

std::vector<std::string> NamedScenarioNames() {
  return {"paper-uncontrolled", "paper-controlled", "paper-slap"};
}

Scenario NamedScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  s.model = "paper";
  if (name == "paper-uncontrolled") {
    s.description =
        "Fig. 8: pushed to 3 m/s and released with the controller off; coasting as in the "
        "controlled run; rolls to ~20° after ~3.5 s and falls";
    s.controlled = false;
    s.x0(0) = kUncontrolledPhi0Deg * kDeg;
    // Same rolling deceleration as the controlled run (0.7 m/s in 10.5 s).
    s.speed = SpeedProfile::Coasting(3.0, 3.0 - 0.7, kRoomTime);
  } else if (name == "paper-controlled") {
    s.description = "Figs. 9-11: phi(0) = -2.25 deg, coasting 1.7 -> 1.0 m/s over 10.5 s";
    s.x0(0) = -2.25 * kDeg;
    s.speed = SpeedProfile::Coasting(1.7, 1.0, kRoomTime);
  } else if (name == "paper-slap") {
    s.description =
        "Figs. 13-15: coasting 2.1 -> 1.6 m/s; a slap of -26 N.m for 0.082 s on the rear frame "
        "at release (t = 0, where the paper's data start)";
    s.speed = SpeedProfile::Coasting(2.1, 1.6, kRoomTime);
    s.disturbances.push_back({0.0, kSlapDuration, kSlapTorque});
  } else {
    std::string names;
    for (const std::string& n : NamedScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "'; expected one of " + names +
                                " or a scenario file path");
  }
  s.duration = kRoomTime;
  return s;
}

Scenario ParseScenario(const std::string& text, const std::string& origin,
                       const std::string& base_dir) {
  // Shape first (plant/README.md, "Limits"): a scenario needs depth 3 (speed → points →
  // a point); 10 000 speed points or pulses, 64 KiB of text would be a very long run.
  input::CheckJsonLimits(text,
                         {.max_bytes = kMaxScenarioBytes,
                          .max_depth = 8,
                          .max_array_length = 10000,
                          .max_object_members = 64,
                          .max_string_length = 4096},
                         origin, "a scenario file within its limits, see plant/README.md");
  const json doc =
      input::ParseJson<json>(text, origin, "a scenario file, see plant/README.md");
  if (!doc.is_object()) {
    throw std::invalid_argument(origin + ": the top level is a JSON " +
                                std::string(doc.type_name()) + "; expected an object");
  }
  const Json j(doc, origin, "");
  j.OnlyKeys({"name", "description", "model", "controlled", "duration_s", "fall_angle_deg",
              "fall_angle_rad", "initial_state", "speed", "max_accel_m_s2", "disturbances",
              "torque_limit_Nm"});
  Scenario s;
  s.name = j.Has("name") ? j.String("name") : std::filesystem::path(origin).stem().string();
  if (j.Has("description")) s.description = j.String("description");
  if (j.Has("model")) s.model = j.String("model");
  s.controlled = j.Bool("controlled", true);
  s.duration = j.Number("duration_s", "the run's length in s");
  if (!(s.duration > 0)) j.Fail("duration_s", "expected a positive number of seconds");
  if (const auto fall = j.OptAngle("fall_angle", "_rad", "_deg")) {
    if (!(*fall > 0 && *fall <= std::numbers::pi / 2))
      j.Fail("fall_angle_deg", "expected an angle in (0, 90] degrees");
    s.fall_angle = *fall;
  }
  if (const auto limit = j.OptNumber("torque_limit_Nm", "the actuator limit in N·m")) {
    if (!(*limit > 0)) j.Fail("torque_limit_Nm", "expected a positive torque in N·m");
    s.torque_limit = *limit;
  }
  if (j.Has("initial_state")) {
    const Json x = j.Object("initial_state");
    x.OnlyKeys({"phi_rad", "phi_deg", "delta_rad", "delta_deg", "phi_dot_rad_s",
                "phi_dot_deg_s", "delta_dot_rad_s", "delta_dot_deg_s"});
    s.x0(0) = x.OptAngle("phi", "_rad", "_deg").value_or(0.0);
    s.x0(1) = x.OptAngle("delta", "_rad", "_deg").value_or(0.0);
    s.x0(2) = x.OptAngle("phi_dot", "_rad_s", "_deg_s").value_or(0.0);
    s.x0(3) = x.OptAngle("delta_dot", "_rad_s", "_deg_s").value_or(0.0);
  }
  const double rho = j.OptNumber("max_accel_m_s2", "the bound ρ on |dv/dt| in m/s²")
                         .value_or(kDefaultMaxAcceleration);
  if (!(rho > 0)) j.Fail("max_accel_m_s2", "expected a positive acceleration bound in m/s²");
  s.speed = ParseSpeed(j.Object("speed"), rho, base_dir);
  if (j.Has("disturbances")) {
    const json& list = j.At("disturbances");
    if (!list.is_array()) j.Fail("disturbances", "expected an array of roll-torque pulses");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string key = "disturbances[" + std::to_string(i) + "]";
      if (!list[i].is_object()) j.Fail(key, "expected an object {t_s, duration_s, roll_torque_Nm}");
      const Json d(list[i], origin, key);
      d.OnlyKeys({"t_s", "duration_s", "roll_torque_Nm"});
      RollTorquePulse p{d.Number("t_s", "the start time in s"),
                        d.Number("duration_s", "the pulse length in s"),
                        d.Number("roll_torque_Nm", "the roll torque in N·m")};
      if (p.t_start < 0) d.Fail("t_s", "expected a start time ≥ 0 s");
      if (!(p.duration > 0)) d.Fail("duration_s", "expected a positive duration in s");
      s.disturbances.push_back(p);
    }
  }
  return s;
}

Scenario LoadScenarioFile(const std::string& path) {
  std::string text;
  try {
    text = input::ReadBoundedFile(path, kMaxScenarioBytes, "scenario file");
  } catch (const std::runtime_error& e) {
    std::string names;
    for (const std::string& n : NamedScenarioNames()) names += (names.empty() ? "" : ", ") + n;
    throw std::runtime_error(std::string(e.what()) + " (expected a readable JSON "
                             "file or one of the scenario names " + names + ")");
  }
  return ParseScenario(text, path, std::filesystem::path(path).parent_path().string());
}

Scenario LoadScenario(const std::string& name_or_path) {
  for (const std::string& n : NamedScenarioNames())
    if (n == name_or_path) return NamedScenario(n);
  return LoadScenarioFile(name_or_path);
}

BicycleSimulator MakeSimulator(const Scenario& scenario, const model::LpvModel& model,
                               SimulatorConfig base) {
  base.fall_angle = scenario.fall_angle;
  if (scenario.torque_limit) base.torque_limit = *scenario.torque_limit;
  return BicycleSimulator(model, scenario.speed,
                          RollDisturbance(scenario.disturbances, "scenario '" + scenario.name + "'"),
                          scenario.x0, base);
}

}  // namespace riderless::plant
