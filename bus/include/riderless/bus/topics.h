#pragma once

/// @file
/// The one table of topics and their QoS. Both backends read it; nothing else chooses a
/// topic name or a QoS.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "riderless/bus/messages.h"

namespace riderless::bus {

enum class Reliability : std::uint8_t { kBestEffort, kReliable };
enum class Durability : std::uint8_t { kVolatile, kTransientLocal };

struct TopicQos {
  Reliability reliability;
  Durability durability;
  /// KEEP_LAST depth, per instance (i.e. per bicycle_id).
  std::int32_t history_depth;
  /// Offered and requested deadline; zero means none.
  std::chrono::nanoseconds deadline;
  /// Heartbeat period of reliable writers. Fast DDS's 3 s default lets a Cyclone reader miss
  /// samples for good after a loss (../shared/reference/dds-notes.md), so reliable topics
  /// set it short.
  std::chrono::nanoseconds heartbeat_period;
};

struct TopicSpec {
  std::string_view name;       ///< DDS topic name
  std::string_view type_name;  ///< IDL scoped type name, identical for both vendors
  TopicQos qos;
};

/// The largest GainSchedule.document the bus hands a reader (Cyclone discards bigger samples
/// on receipt: Internal/MaxSampleSize). Above the gain schedule parser's own limit (1 MiB,
/// gains/README.md "Limits"), so that a document over that limit still reaches the
/// controller and is refused with an acknowledgement that names the limit.
inline constexpr std::size_t kMaxGainDocumentBytes = 4 << 20;

/// The control period the whole system is built around (the paper's 10 ms).
inline constexpr std::chrono::nanoseconds kControlPeriod = std::chrono::milliseconds(10);

template <typename T>
struct Topic;  // specialised below, one per message type

// State and command: best-effort keep-last-1, because a late sample is worse than none (a
// reliable resend would hold back the fresher one behind it), with the period as deadline.
template <>
struct Topic<State> {
  static constexpr TopicSpec kSpec{"riderless/state", "riderless::msg::State",
                                   {Reliability::kBestEffort, Durability::kVolatile, 1,
                                    kControlPeriod, std::chrono::nanoseconds(0)}};
};
template <>
struct Topic<Command> {
  static constexpr TopicSpec kSpec{"riderless/command", "riderless::msg::Command",
                                   {Reliability::kBestEffort, Durability::kVolatile, 1,
                                    kControlPeriod, std::chrono::nanoseconds(0)}};
};
// Health: every level change matters to an operator, so reliable; transient-local so a
// dashboard that joins late still gets the last changes per bicycle, i.e. the levels now.
// (Volatile would also lose changes written in the moment between one side matching and the
// other: Cyclone's volatile reader starts from the writer's next sample.)
template <>
struct Topic<Health> {
  static constexpr TopicSpec kSpec{"riderless/health", "riderless::msg::Health",
                                   {Reliability::kReliable, Durability::kTransientLocal, 32,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};
// Gains and acknowledgements: reliable and transient-local, so a controller that starts
// after a push still receives the last schedule pushed for its bicycle.
template <>
struct Topic<GainSchedule> {
  static constexpr TopicSpec kSpec{"riderless/gains", "riderless::msg::GainSchedule",
                                   {Reliability::kReliable, Durability::kTransientLocal, 1,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};
template <>
struct Topic<GainScheduleAck> {
  static constexpr TopicSpec kSpec{"riderless/gains_ack", "riderless::msg::GainScheduleAck",
                                   {Reliability::kReliable, Durability::kTransientLocal, 16,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};

}  // namespace riderless::bus
