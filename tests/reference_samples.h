#pragma once

// Reference samples for the cross-vendor tests: every field of every topic gets a value
// that depends on the index, so a swapped, truncated or mis-decoded field shows up.

#include <cmath>
#include <cstdint>
#include <string>

#include "riderless/bus/messages.h"

namespace riderless::bus::testing_samples {

template <typename T>
T Reference(int i);

inline double D(int i, int field) { return (i + 1) * 1.0e-3 * std::pow(-1.7, field); }

template <>
inline State Reference<State>(int i) {
  State s;
  s.bicycle_id = 100u + static_cast<std::uint32_t>(i);
  s.source_id = 0xCAFE0000u + static_cast<std::uint32_t>(i);
  s.sequence_number = 0x1'0000'0000ull + static_cast<std::uint64_t>(i);
  s.sample_time_ns = -1'234'567'890'123LL - i;
  s.phi = D(i, 1);
  s.delta = D(i, 2);
  s.phi_dot = D(i, 3);
  s.delta_dot = D(i, 4);
  s.speed = 1.7 + D(i, 5);
  s.applied_torque = D(i, 6);
  s.roll_disturbance = D(i, 7);
  s.command_latency_ns = 250'000 + i;
  s.commands_late = 3u + static_cast<std::uint64_t>(i);
  s.commands_missing = 5u + static_cast<std::uint64_t>(i);
  s.commands_rejected = 7u + static_cast<std::uint64_t>(i);
  s.model_name = std::string(60, 'm') + std::to_string(i % 10) + "xyz";  // exactly 64
  s.actuator_limit = 1.5 + i;
  s.run_ended = (i % 2) == 1;
  s.link_lost = (i % 3) == 1;
  s.link_errors = 11u + static_cast<std::uint64_t>(i);
  s.commander = "0110a1d6cc5d126db5243612.0000020" + std::to_string(i % 10);  // exactly 33
  s.commander_source_id = 0xBEEF0000u + static_cast<std::uint32_t>(i);
  s.commander_changes = 11u + static_cast<std::uint64_t>(i);
  s.foreign_commands = 13u + static_cast<std::uint64_t>(i);
  s.foreign_writer = std::string(40, 'f');  // exactly 40
  return s;
}

template <>
inline Command Reference<Command>(int i) {
  Command c;
  c.bicycle_id = 100u + static_cast<std::uint32_t>(i);
  c.source_id = 0xBEEF0000u + static_cast<std::uint32_t>(i);
  c.state_sequence_number = 0x2'0000'0000ull + static_cast<std::uint64_t>(i);
  c.state_sample_time_ns = 9'876'543'210LL + i;
  c.sent_time_ns = 9'876'543'999LL + i;
  c.compute_time_ns = 1234 + i;
  c.torque = -D(i, 1);
  c.torque_unsaturated = -D(i, 2) * 100;
  c.saturated = (i % 2) == 0;
  c.speed_clamped = (i % 3) == 0;
  c.failsafe = (i % 4) == 1;
  c.schedule_id = "paper-prototype-" + std::to_string(i);
  c.ownership_strength = -5 + i;
  return c;
}

template <>
inline Health Reference<Health>(int i) {
  Health h;
  h.bicycle_id = 100u + static_cast<std::uint32_t>(i);
  h.source_id = 77u + static_cast<std::uint32_t>(i);
  h.time_ns = 555'000'000'000LL + i;
  h.rule = i % 2 ? "deadline" : "saturation";
  h.level = static_cast<HealthLevel>(i % 4);
  h.subject = "controller";
  h.value = D(i, 3);
  h.message = "roll " + std::to_string(i) + " crossed " + std::string(200, '.');
  return h;
}

template <>
inline GainSchedule Reference<GainSchedule>(int i) {
  GainSchedule g;
  g.bicycle_id = 100u + static_cast<std::uint32_t>(i);
  g.request_id = 0xABCDEF00ull + static_cast<std::uint64_t>(i);
  g.schedule_id = "sched-" + std::to_string(i);
  // About the size of a real schedule file (N = 100 design points), so it is fragmented
  // on the wire by both vendors.
  std::string doc = "{\"index\": " + std::to_string(i) + ", \"K\": [";
  for (int k = 0; k < 3000; ++k) {
    doc += std::to_string(k * 0.001 * (i + 1)) + (k + 1 < 3000 ? ", " : "");
  }
  doc += "]}";
  g.document = doc;
  return g;
}

template <>
inline GainScheduleAck Reference<GainScheduleAck>(int i) {
  GainScheduleAck a;
  a.bicycle_id = 100u + static_cast<std::uint32_t>(i);
  a.source_id = 99u + static_cast<std::uint32_t>(i);
  a.request_id = 0xABCDEF00ull + static_cast<std::uint64_t>(i);
  a.schedule_id = "sched-" + std::to_string(i);
  a.accepted = (i % 2) == 1;
  a.active_schedule_id = "paper-prototype";
  a.reason = i % 2 ? "" : "K has 3 entries at speeds[4]: expected 4";
  return a;
}

template <typename T>
int IndexOf(const T& sample) {
  return static_cast<int>(sample.bicycle_id) - 100;
}

}  // namespace riderless::bus::testing_samples
