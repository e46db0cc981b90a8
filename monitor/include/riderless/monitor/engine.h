#pragma once

/// @file
/// The monitor's rule engine. It knows nothing of DDS: it is fed samples (the bus's plain
/// message structs) and the monitor's clock, and it returns events, one per level change of
/// a rule for a subject. One engine holds any number of bicycles, each with its own rules,
/// so a single monitor process can watch a fleet on one domain.
///
/// Times: `now_ns` is the monitor's clock (CLOCK_MONOTONIC of the monitor host) at which a
/// sample was taken from the bus; windows and silences are measured on it. Latencies and
/// stream intervals come from the samples themselves and are on the plant's clock, so the
/// monitor needs no clock sync with the plant or the controller.
///
/// Not thread-safe: one thread feeds it (see monitor_main.cc).

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "riderless/bus/messages.h"
#include "riderless/monitor/channel.h"
#include "riderless/monitor/config.h"

namespace riderless::monitor {

enum class Rule : std::uint8_t { kSaturation, kDeadline, kRoll, kLiveness, kGains };
inline constexpr int kRuleCount = 5;
inline constexpr int kLevelCount = 4;

/// "saturation" | "deadline" | "roll" | "liveness" | "gains".
std::string_view RuleName(Rule rule);

/// One level change of one rule for one subject.
struct Event {
  std::int64_t time_ns = 0;      ///< monitor clock
  std::uint32_t bicycle_id = 0;  ///< 0: domain-wide (the bus's own status)
  Rule rule = Rule::kLiveness;
  Level level = Level::kOk;
  Level previous = Level::kOk;
  /// Where: "plant", "controller", "command", "state", "compute", "controller-input",
  /// "speed-range", a schedule id, or "bus/<topic>".
  std::string subject;
  std::uint32_t source_id = 0;  ///< the process it is about, 0 when none or unknown
  double value = 0;             ///< the value that crossed the threshold, SI units
  std::string message;          ///< what crossed which threshold, for a human
};

/// What a reader knows about its writers, as counters (mirrors bus::ReaderStatus, which the
/// engine does not include so that it stays free of the bus's DDS-facing header).
struct ReaderCounters {
  std::int32_t matched_writers = 0;
  std::int32_t alive_writers = 0;
  std::uint64_t requested_deadline_missed = 0;
  std::uint64_t samples_lost = 0;
};

/// Counts and worst level of a run: what `--json` prints last.
struct Summary {
  Level worst = Level::kOk;
  /// counts[rule][level]: events that entered `level` for `rule`.
  std::array<std::array<std::uint64_t, kLevelCount>, kRuleCount> counts{};
  std::uint64_t states = 0, commands = 0, acks = 0;
  std::uint64_t ignored = 0;  ///< samples for bicycles this engine does not watch
  std::uint64_t saturated_commands = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t bicycles = 0;
};

class BicycleRules;  // the rules of one bicycle (engine.cc)

class Engine {
 public:
  /// Watches `bicycle_id` only, or every bicycle seen when it is nullopt. `start_ns` is the
  /// monitor's start (startup grace for liveness is counted from it).
  Engine(MonitorConfig config, std::int64_t start_ns, std::optional<std::uint32_t> bicycle_id);
  ~Engine();
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  /// One sample each, as taken from the bus at monitor time `now_ns`. O(1), no allocation
  /// unless a level changes (or a bicycle is seen for the first time).
  void OnState(const bus::State& s, std::int64_t now_ns);
  void OnCommand(const bus::Command& c, std::int64_t now_ns);
  void OnAck(const bus::GainScheduleAck& a, std::int64_t now_ns);
  /// The bus's reader status for `topic` ("riderless/state", ...), polled periodically.
  void OnReaderStatus(std::string_view topic, const ReaderCounters& status, std::int64_t now_ns);
  /// Time passes: silences, expiring windows and hold times. Call once per period.
  void Tick(std::int64_t now_ns);

  /// Events since the last TakeEvents, in order.
  const std::vector<Event>& events() const { return events_; }
  /// Moves the pending events to the end of `out`.
  void TakeEvents(std::vector<Event>& out);

  const Summary& summary() const { return summary_; }
  const MonitorConfig& config() const { return config_; }
  /// The current level of `rule` for `subject` of `bicycle_id` (OK if never raised).
  Level CurrentLevel(std::uint32_t bicycle_id, Rule rule, std::string_view subject) const;
  /// The worst current level over every rule and bicycle.
  Level CurrentWorst() const;

  /// Records an event (used by the rules; public so that they can live in engine.cc).
  void Emit(Event e);

 private:
  BicycleRules* Find(std::uint32_t bicycle_id, std::int64_t now_ns);
  struct BusTopic;

  MonitorConfig config_;
  std::int64_t start_ns_;
  std::optional<std::uint32_t> only_;
  std::unordered_map<std::uint32_t, std::unique_ptr<BicycleRules>> bicycles_;
  // One-entry cache: most samples on a single-bicycle domain hit the same bicycle.
  std::uint32_t last_id_ = 0;
  BicycleRules* last_ = nullptr;
  std::vector<std::unique_ptr<BusTopic>> bus_topics_;
  std::vector<Event> events_;
  Summary summary_;
};

}  // namespace riderless::monitor
