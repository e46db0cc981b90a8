#include "riderless/monitor/config.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"

namespace riderless::monitor {
namespace {

using nlohmann::json;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::string_view kFormat = "riderless.monitor-config/1";

std::string Where(std::string_view where, std::string_view key) {
  return std::string(where) + ": \"" + std::string(key) + "\"";
}

/// Reads the keys of one JSON object, refusing unknown ones, so a typo is an error rather
/// than a silently ignored threshold.
class Section {
 public:
  Section(const json& j, std::string where, std::string prefix)
      : j_(j), where_(std::move(where)), prefix_(std::move(prefix)) {
    if (!j_.is_object()) {
      throw ConfigError(where_ + ": \"" + prefix_ + "\" must be an object, got " + input::Describe(j_));
    }
  }
  ~Section() = default;

  /// Positive number (or ≥ 0 with allow_zero) scaled by `scale` into `out`.
  template <typename T>
  void Number(std::string_view key, double scale, T& out, bool allow_zero = false) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_number()) Fail(key, *v, "a number");
    const double x = v->get<double>();
    if (!std::isfinite(x) || x < 0 || (!allow_zero && x == 0)) {
      Fail(key, *v, allow_zero ? "a finite number ≥ 0" : "a finite number > 0");
    }
    if constexpr (std::is_integral_v<T>) {
      out = static_cast<T>(std::llround(x * scale));
    } else {
      out = static_cast<T>(x * scale);
    }
  }
  void Count(std::string_view key, int& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_number_integer() || v->get<long long>() < 1 || v->get<long long>() > 1'000'000) {
      Fail(key, *v, "an integer in 1..1000000");
    }
    out = v->get<int>();
  }
  void Fraction(std::string_view key, double& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_number() || !(v->get<double>() > 0 && v->get<double>() <= 1)) {
      Fail(key, *v, "a fraction in (0, 1]");
    }
    out = v->get<double>();
  }
  void Bool(std::string_view key, bool& out) {
    const json* v = Find(key);
    if (v == nullptr) return;
    if (!v->is_boolean()) Fail(key, *v, "true or false");
    out = v->get<bool>();
  }
  const json* Object(std::string_view key) { return Find(key); }
  void Known(std::string_view key) { known_.insert(std::string(key)); }

  /// Throws on the first key that no reader asked for.
  void RejectUnknown() const {
    for (const auto& [k, v] : j_.items()) {
      if (!known_.count(k)) {
        std::string accepted;
        for (const auto& a : known_) accepted += (accepted.empty() ? "" : ", ") + a;
        throw ConfigError(Where(where_, Path(k)) + ": unknown key; accepted here: " + accepted);
      }
    }
  }

 private:
  const json* Find(std::string_view key) {
    known_.insert(std::string(key));
    auto it = j_.find(std::string(key));
    return it == j_.end() ? nullptr : &*it;
  }
  std::string Path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
  }
  [[noreturn]] void Fail(std::string_view key, const json& v, std::string_view expected) const {
    throw ConfigError(Where(where_, Path(key)) + " is " + input::Describe(v) + ", expected " +
                      std::string(expected));
  }

  const json& j_;
  std::string where_;
  std::string prefix_;
  std::set<std::string> known_;
};

}  // namespace

void ApplyConfigJson(std::string_view text, std::string_view where, MonitorConfig& c) {
  // Shape first (monitor/README.md, "Limits"): the format is depth 2, about 40 keys.
  json j;
  try {
    input::CheckJsonLimits(text,
                           {.max_bytes = kMaxConfigBytes,
                            .max_depth = 8,
                            .max_array_length = 1024,
                            .max_object_members = 256,
                            .max_string_length = 4096},
                           std::string(where), "a monitor config within its limits");
    j = input::ParseJson<json>(text, std::string(where));
  } catch (const std::invalid_argument& e) {
    throw ConfigError(e.what());
  }
  Section top(j, std::string(where), "");
  if (const json* f = top.Object("format"); f != nullptr && *f != kFormat) {
    throw ConfigError(Where(where, "format") + " is " + input::Describe(*f) + ", expected \"" +
                      std::string(kFormat) + "\"");
  }
  top.Number("period_ms", 1e6, c.period_ns);
  top.Number("clear_hold_ms", 1e6, c.clear_hold_ns, true);
  const std::string w(where);
  if (const json* s = top.Object("saturation")) {
    Section sec(*s, w, "saturation");
    sec.Number("window_s", 1e9, c.saturation.window_ns);
    sec.Bool("warn_on_any", c.saturation.warn_on_any);
    sec.Fraction("warn_fraction", c.saturation.warn_fraction);
    sec.Fraction("error_fraction", c.saturation.error_fraction);
    sec.RejectUnknown();
  }
  if (const json* s = top.Object("deadline")) {
    Section sec(*s, w, "deadline");
    sec.Number("budget_ms", 1e6, c.deadline.budget_ns, true);
    sec.Number("window_s", 1e9, c.deadline.window_ns);
    sec.Count("warn_misses", c.deadline.warn_misses);
    sec.Count("error_misses", c.deadline.error_misses);
    sec.Number("jitter_warn_ms", 1e6, c.deadline.jitter_warn_ns);
    sec.Number("jitter_error_ms", 1e6, c.deadline.jitter_error_ns);
    sec.Count("state_gap_warn", c.deadline.state_gap_warn);
    sec.Count("state_gap_error", c.deadline.state_gap_error);
    sec.Number("compute_warn_ms", 1e6, c.deadline.compute_warn_ns);
    sec.Number("compute_error_ms", 1e6, c.deadline.compute_error_ns);
    sec.Count("bus_warn_misses", c.deadline.bus_warn_misses);
    sec.RejectUnknown();
  }
  if (const json* s = top.Object("roll")) {
    Section sec(*s, w, "roll");
    sec.Number("warn_deg", kDeg, c.roll.warn_rad);
    sec.Number("error_deg", kDeg, c.roll.error_rad);
    sec.Number("fallen_deg", kDeg, c.roll.fallen_rad);
    sec.Number("hysteresis_deg", kDeg, c.roll.hysteresis_rad, true);
    sec.RejectUnknown();
  }
  if (const json* s = top.Object("liveness")) {
    Section sec(*s, w, "liveness");
    sec.Count("warn_periods", c.liveness.warn_periods);
    sec.Count("stale_periods", c.liveness.stale_periods);
    sec.Number("startup_grace_s", 1e9, c.liveness.startup_grace_ns);
    sec.Count("second_source_periods", c.liveness.second_source_periods);
    sec.Number("restart_hold_s", 1e9, c.liveness.restart_hold_ns, true);
    sec.Bool("expect_controller", c.liveness.expect_controller);
    sec.RejectUnknown();
  }
  if (const json* s = top.Object("gains")) {
    Section sec(*s, w, "gains");
    sec.Number("rejected_hold_s", 1e9, c.gains.rejected_hold_ns, true);
    sec.RejectUnknown();
  }
  top.RejectUnknown();
  Validate(c, where);
}

MonitorConfig LoadConfig(const std::string& path, MonitorConfig defaults) {
  std::string text;
  try {
    text = input::ReadBoundedFile(path, kMaxConfigBytes, "monitor config file");
  } catch (const std::exception& e) {
    throw ConfigError(e.what());
  }
  ApplyConfigJson(text, path, defaults);
  return defaults;
}

void Validate(const MonitorConfig& c, std::string_view where) {
  auto require = [&](bool ok, std::string_view what) {
    if (!ok) throw ConfigError(std::string(where) + ": " + std::string(what));
  };
  require(c.period_ns > 0, "period_ms must be > 0");
  require(c.roll.warn_rad < c.roll.error_rad && c.roll.error_rad < c.roll.fallen_rad,
          "roll thresholds must be ordered warn_deg < error_deg < fallen_deg");
  require(c.roll.hysteresis_rad < c.roll.warn_rad, "roll.hysteresis_deg must be < warn_deg");
  require(c.saturation.warn_fraction <= c.saturation.error_fraction,
          "saturation.warn_fraction must be ≤ error_fraction");
  require(c.deadline.warn_misses <= c.deadline.error_misses,
          "deadline.warn_misses must be ≤ error_misses");
  require(c.deadline.jitter_warn_ns <= c.deadline.jitter_error_ns,
          "deadline.jitter_warn_ms must be ≤ jitter_error_ms");
  require(c.deadline.state_gap_warn <= c.deadline.state_gap_error,
          "deadline.state_gap_warn must be ≤ state_gap_error");
  require(c.deadline.compute_warn_ns <= c.deadline.compute_error_ns,
          "deadline.compute_warn_ms must be ≤ compute_error_ms");
  require(c.liveness.warn_periods < c.liveness.stale_periods,
          "liveness.warn_periods must be < stale_periods");
  // The windows are binned per period; a bound keeps the per-bicycle state small.
  require(c.saturation.window_ns / c.period_ns <= 4096 && c.deadline.window_ns / c.period_ns <= 4096,
          "saturation.window_s and deadline.window_s must be at most 4096 periods");
}

std::string ToJson(const MonitorConfig& c) {
  auto ms = [](std::int64_t ns) { return static_cast<double>(ns) / 1e6; };
  auto s = [](std::int64_t ns) { return static_cast<double>(ns) / 1e9; };
  json j = {
      {"format", kFormat},
      {"period_ms", ms(c.period_ns)},
      {"clear_hold_ms", ms(c.clear_hold_ns)},
      {"saturation",
       {{"window_s", s(c.saturation.window_ns)},
        {"warn_on_any", c.saturation.warn_on_any},
        {"warn_fraction", c.saturation.warn_fraction},
        {"error_fraction", c.saturation.error_fraction}}},
      {"deadline",
       {{"budget_ms", ms(c.deadline.budget_ns)},
        {"window_s", s(c.deadline.window_ns)},
        {"warn_misses", c.deadline.warn_misses},
        {"error_misses", c.deadline.error_misses},
        {"jitter_warn_ms", ms(c.deadline.jitter_warn_ns)},
        {"jitter_error_ms", ms(c.deadline.jitter_error_ns)},
        {"state_gap_warn", c.deadline.state_gap_warn},
        {"state_gap_error", c.deadline.state_gap_error},
        {"compute_warn_ms", ms(c.deadline.compute_warn_ns)},
        {"compute_error_ms", ms(c.deadline.compute_error_ns)},
        {"bus_warn_misses", c.deadline.bus_warn_misses}}},
      {"roll",
       {{"warn_deg", c.roll.warn_rad / kDeg},
        {"error_deg", c.roll.error_rad / kDeg},
        {"fallen_deg", c.roll.fallen_rad / kDeg},
        {"hysteresis_deg", c.roll.hysteresis_rad / kDeg}}},
      {"liveness",
       {{"warn_periods", c.liveness.warn_periods},
        {"stale_periods", c.liveness.stale_periods},
        {"startup_grace_s", s(c.liveness.startup_grace_ns)},
        {"second_source_periods", c.liveness.second_source_periods},
        {"restart_hold_s", s(c.liveness.restart_hold_ns)},
        {"expect_controller", c.liveness.expect_controller}}},
      {"gains", {{"rejected_hold_s", s(c.gains.rejected_hold_ns)}}},
  };
  return j.dump(2);
}

}  // namespace riderless::monitor
