#pragma once

/// @file
/// The bus's message types, as plain C++ values. They mirror idl/riderless.idl field by
/// field (that file is the source of truth for meaning, units and signs); the backends
/// convert them to and from each vendor's generated types. Fixed-size strings keep State,
/// Command and Health free of heap allocation, so they can cross the 10 ms path.

#include <algorithm>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace riderless::bus {

/// A bounded string stored inline (the IDL's string<N>). Assigning a longer value truncates
/// it: these fields are identifiers and messages, never data to be parsed back.
template <std::size_t N>
class BoundedString {
 public:
  BoundedString() { data_[0] = '\0'; }
  BoundedString(std::string_view s) { assign(s); }  // NOLINT: implicit by design
  BoundedString& operator=(std::string_view s) {
    assign(s);
    return *this;
  }
  void assign(std::string_view s) {
    size_ = std::min(s.size(), N);
    std::copy_n(s.data(), size_, data_.data());
    data_[size_] = '\0';
  }
  std::string_view view() const { return {data_.data(), size_}; }
  std::string str() const { return std::string(view()); }
  const char* c_str() const { return data_.data(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  static constexpr std::size_t capacity() { return N; }
  friend bool operator==(const BoundedString& a, const BoundedString& b) {
    return a.view() == b.view();
  }
  friend bool operator==(const BoundedString& a, std::string_view b) { return a.view() == b; }

 private:
  std::array<char, N + 1> data_{};
  std::size_t size_ = 0;
};

/// riderless::msg::State — plant → controller every period.
struct State {
  std::uint32_t bicycle_id = 0;
  std::uint32_t source_id = 0;
  std::uint64_t sequence_number = 0;
  std::int64_t sample_time_ns = 0;
  double phi = 0, delta = 0, phi_dot = 0, delta_dot = 0;
  double speed = 0;
  double applied_torque = 0;
  double roll_disturbance = 0;
  std::int64_t command_latency_ns = -1;
  std::uint64_t commands_late = 0;
  std::uint64_t commands_missing = 0;
  std::uint64_t commands_rejected = 0;
  BoundedString<64> model_name;
  double actuator_limit = 0;
  bool run_ended = false;
  bool link_lost = false;
  std::uint64_t link_errors = 0;
  BoundedString<40> commander;
  std::uint32_t commander_source_id = 0;
  std::uint64_t commander_changes = 0;
  std::uint64_t foreign_commands = 0;
  BoundedString<40> foreign_writer;
  bool operator==(const State&) const = default;
};

/// riderless::msg::Command — controller → plant, one per State.
struct Command {
  std::uint32_t bicycle_id = 0;
  std::uint32_t source_id = 0;
  std::uint64_t state_sequence_number = 0;
  std::int64_t state_sample_time_ns = 0;
  std::int64_t sent_time_ns = 0;
  std::int64_t compute_time_ns = 0;
  double torque = 0;
  double torque_unsaturated = 0;
  bool saturated = false;
  bool speed_clamped = false;
  bool failsafe = false;
  BoundedString<64> schedule_id;
  std::int32_t ownership_strength = 0;
  bool operator==(const Command&) const = default;
};

enum class HealthLevel : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
std::string_view ToString(HealthLevel level);

/// riderless::msg::Health — monitor → anyone, on each level change of a rule.
struct Health {
  std::uint32_t bicycle_id = 0;
  std::uint32_t source_id = 0;
  std::int64_t time_ns = 0;
  BoundedString<32> rule;
  HealthLevel level = HealthLevel::kOk;
  BoundedString<64> subject;
  double value = 0;
  BoundedString<256> message;
  bool operator==(const Health&) const = default;
};

/// riderless::msg::GainSchedule — a whole gain schedule file pushed to controllers.
struct GainSchedule {
  std::uint32_t bicycle_id = 0;
  std::uint64_t request_id = 0;
  BoundedString<64> schedule_id;
  std::string document;
  bool operator==(const GainSchedule&) const = default;
};

/// riderless::msg::GainScheduleAck — a controller's answer to a GainSchedule.
struct GainScheduleAck {
  std::uint32_t bicycle_id = 0;
  std::uint32_t source_id = 0;
  std::uint64_t request_id = 0;
  BoundedString<64> schedule_id;
  bool accepted = false;
  BoundedString<64> active_schedule_id;
  BoundedString<512> reason;
  bool operator==(const GainScheduleAck&) const = default;
};

}  // namespace riderless::bus
