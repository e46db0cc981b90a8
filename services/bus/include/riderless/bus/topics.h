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
  /// samples for good after a loss (docs/vendor-facts.md), so reliable topics
  /// set it short.
  std::chrono::nanoseconds heartbeat_period;
  /// DDS OWNERSHIP: false SHARED (every writer's samples reach every reader), true EXCLUSIVE
  /// (per instance, a reader takes only the samples of the alive writer of highest
  /// OWNERSHIP_STRENGTH; WriterOptions sets a writer's strength).
  bool exclusive_ownership = false;
  /// Writers offer LIVELINESS MANUAL_BY_TOPIC with this lease (every write asserts it);
  /// zero: the default, AUTOMATIC with an infinite lease. A Cyclone DDS reader tracks a
  /// writer by the lease the writer offers and requests the default; a Fast DDS 2.9 reader
  /// tracks writers only by the lease it requests, so it requests the same one.
  std::chrono::nanoseconds writer_liveliness_lease{0};
  /// The largest serialized sample a reader of this topic accepts; larger ones are dropped on
  /// receipt, before any allocation of their size. Zero: the vendor's default (unbounded for
  /// unbounded strings). Cyclone DDS sets it once per domain (Internal/MaxSampleSize, from
  /// kMaxGainDocumentBytes); Fast DDS 2.9 per reader, as the type's size with preallocated
  /// payloads (a bigger DATA or DATA_FRAG finds no room and is released).
  std::size_t max_sample_bytes = 0;
};

struct TopicSpec {
  std::string_view name;       ///< DDS topic name
  std::string_view type_name;  ///< IDL scoped type name, identical for both vendors
  TopicQos qos;
};

/// The largest GainSchedule.document the bus hands a reader (Cyclone discards bigger samples
/// on receipt: Internal/MaxSampleSize). Above the gain schedule parser's own limit (1 MiB,
/// gains/README.md "Limits") by 128 KiB, so that a document just over that limit still
/// reaches the controller and is refused with an acknowledgement that names the limit; and
/// no more above it, because a big sample holds up the State behind it: a controller's
/// Cyclone DDS receives every unicast sample on one thread (recvUC), so the State that
/// arrives behind a sample waits for all of it. Measured on the 2-core test machine: a
/// 2 MiB document delayed the State 10-13 ms (a missed period in 2 of 6 runs with --rt, 7 of
/// 10 without); 1 MiB, 3-6 ms and none missed (it was 4 MiB until then).
inline constexpr std::size_t kMaxGainDocumentBytes = (1 << 20) + (128 << 10);
/// A GainSchedule sample's serialized size at most: the document and room for the rest.
inline constexpr std::size_t kMaxGainSampleBytes = kMaxGainDocumentBytes + 1024;

/// The instances (bicycles) a reader keeps at once: every Fast DDS reader, and Cyclone DDS's
/// best-effort ones (State, Command). A reader of every bicycle (a fleet's monitor, `riderless
/// echo`) takes a fleet of up to this many. (Fast DDS 2.9's default is 10: a Fast DDS monitor
/// of twelve bicycles lost three of them to it.) A writer of as many made-up live bicycle ids
/// fills them and later bicycles' samples are dropped; a reliable Cyclone reader keeps no
/// limit, because its refusal would stall the process's receive thread
/// (cyclone_participant.cc).
inline constexpr std::int32_t kMaxReaderInstances = 256;

/// The control period the whole system is built around (the paper's 10 ms).
inline constexpr std::chrono::nanoseconds kControlPeriod = std::chrono::milliseconds(10);

template <typename T>
struct Topic;  // specialised below, one per message type

// State and command: best-effort keep-last-1, because a late sample is worse than none (a
// reliable resend would hold back the fresher one behind it), with the period as deadline.
template <>
struct Topic<State> {
  static constexpr TopicSpec kSpec{"riderless/state", Fields<State>::kTypeName,
                                   {Reliability::kBestEffort, Durability::kVolatile, 1,
                                    kControlPeriod, std::chrono::nanoseconds(0)}};
};
// The plant's status: what changes a few times a run. Reliable, because a lost change (a
// takeover, a foreign writer's first command) would otherwise wait for the next one-second
// repeat; transient-local keep-last-1, so a monitor, a controller or `riderless echo` that
// starts after the plant gets its latest status at once, per bicycle.
template <>
struct Topic<PlantStatus> {
  static constexpr TopicSpec kSpec{"riderless/plant_status", Fields<PlantStatus>::kTypeName,
                                   {Reliability::kReliable, Durability::kTransientLocal, 1,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};
// Commands are SHARED: every controller's commands (a primary's, a hot standby's, and any
// other writer's) reach the plant, which decides whose command it applies by one rule on
// every vendor pairing (plant/include/riderless/plant/command_arbiter.h,
// docs/arbitration.md). EXCLUSIVE ownership was given up: Fast DDS 2.9 cannot hold a writer
// back before its ownership arbitration (its content filter gets no writer identity), so a
// writer claiming a higher strength took the instance there, and Cyclone DDS 0.10 renews a
// dead owner's deadline on samples it rejects by ownership, which needed a liveliness lease
// of its own. EXCLUSIVE and SHARED endpoints do not match (RxO): a build before this one does
// not talk to this one's command topic, nor does a writer that asks for EXCLUSIVE.
//
// The deadline (one and a half periods) now means "no command of any writer for 15 ms", for
// the monitor. History 16 per instance: all writers of one bicycle share it, and the plant
// takes every sample as it arrives in the command's window, so a flood from one writer must
// outrun the plant's taking by 16 samples before a controller's unread command is pushed out
// (at 10 kHz that is a 1.6 ms stall of the plant's thread inside the window).
inline constexpr std::chrono::nanoseconds kCommandDeadline = kControlPeriod * 3 / 2;
template <>
struct Topic<Command> {
  static constexpr TopicSpec kSpec{"riderless/command", Fields<Command>::kTypeName,
                                   {Reliability::kBestEffort, Durability::kVolatile, 16,
                                    kCommandDeadline, std::chrono::nanoseconds(0), false}};
};
// Health: every level change matters to an operator, so reliable; transient-local so a
// dashboard that joins late still gets the last changes per bicycle, i.e. the levels now.
// (Volatile would also lose changes written in the moment between one side matching and the
// other: Cyclone's volatile reader starts from the writer's next sample.)
template <>
struct Topic<Health> {
  static constexpr TopicSpec kSpec{"riderless/health", Fields<Health>::kTypeName,
                                   {Reliability::kReliable, Durability::kTransientLocal, 32,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};
// Gains and acknowledgements: reliable and transient-local, so a controller that starts
// after a push still receives the last schedule pushed for its bicycle.
template <>
struct Topic<GainSchedule> {
  static constexpr TopicSpec kSpec{"riderless/gains", Fields<GainSchedule>::kTypeName,
                                   {Reliability::kReliable, Durability::kTransientLocal, 1,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50),
                                    false, std::chrono::nanoseconds(0), kMaxGainSampleBytes}};
};
template <>
struct Topic<GainScheduleAck> {
  static constexpr TopicSpec kSpec{"riderless/gains_ack", Fields<GainScheduleAck>::kTypeName,
                                   {Reliability::kReliable, Durability::kTransientLocal, 16,
                                    std::chrono::nanoseconds(0), std::chrono::milliseconds(50)}};
};

}  // namespace riderless::bus
