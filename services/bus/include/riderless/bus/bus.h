#pragma once

/// @file
/// The middleware-neutral bus: a participant on one DDS domain, typed writers and readers
/// for the topics in topics.h. A Fast DDS and a Cyclone DDS backend implement it; a process
/// picks one at run time and talks on the wire to processes that picked the other.
///
/// Everything above bus/ uses only this header, topics.h, messages.h and options.h.

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "riderless/bus/messages.h"
#include "riderless/bus/options.h"
#include "riderless/bus/topics.h"

namespace riderless::bus {

/// What a writer knows about the readers it matched (DDS publication statuses).
struct WriterStatus {
  std::int32_t matched_readers = 0;
  std::uint64_t offered_deadline_missed = 0;  ///< total, DDS offered-deadline-missed
};

/// What a reader knows about the writers it matched (DDS subscription statuses).
struct ReaderStatus {
  std::int32_t matched_writers = 0;
  std::int32_t alive_writers = 0;                 ///< DDS liveliness-changed alive_count
  std::uint64_t liveliness_changes = 0;           ///< total alive/not-alive transitions
  std::uint64_t requested_deadline_missed = 0;    ///< total, DDS requested-deadline-missed
  std::uint64_t samples_lost = 0;                 ///< total, DDS sample-lost
  std::uint64_t samples_rejected = 0;             ///< total, DDS sample-rejected
};

/// A DDS writer's identity: its RTPS GUID (participant prefix, 12 bytes; entity id, 4), the
/// same whichever vendor wrote or read it. All zero: not known.
struct WriterId {
  std::array<std::uint8_t, 16> guid{};
  bool known() const;
  /// "prefix.entity" in hex, e.g. "010f6a3b9c2d000001000000.00000103" (33 characters).
  std::string ToString() const;
  /// The same into a buffer, without allocating (NUL-terminated).
  std::array<char, 34> Chars() const noexcept;
  friend bool operator==(const WriterId&, const WriterId&) = default;
};

/// What the middleware says about one taken sample.
struct SampleInfo {
  WriterId writer;
  /// The writer's OWNERSHIP_STRENGTH as discovered, where the middleware says it (Cyclone DDS
  /// does; Fast DDS 2.9's DataReader::get_matched_publication_data is not implemented).
  std::optional<std::int32_t> ownership_strength;
};

/// How a writer is created.
struct WriterOptions {
  /// OWNERSHIP_STRENGTH, for topics with exclusive ownership (TopicQos): of the alive writers
  /// of one instance, readers take the strongest one's samples.
  std::int32_t ownership_strength = 0;
  /// The DDS partition the writer is in (issue 28, docs/fleet.md): "" the default partition,
  /// where every process of this project still is; otherwise one literal name, printable, no
  /// `*`, `?`, `[`, `]` or `\` (ValidatePartition). A pattern is refused: the vendors disagree
  /// on a pattern against a pattern.
  std::string partition{};
  /// The bicycle the writer writes for (0: the whole domain, e.g. a monitor's Health for every
  /// bicycle). With Partitions::kPerBicycle a writer with no explicit partition is put in
  /// BicyclePartition(bicycle_id); one that names neither is refused. Ignored otherwise.
  std::optional<std::uint32_t> bicycle_id{};
};

template <typename T>
class Writer {
 public:
  virtual ~Writer() = default;
  /// Publishes one sample. Never blocks on a best-effort topic; on a reliable one it may
  /// block up to the vendor's max_blocking_time. Returns false if the middleware refused it.
  [[nodiscard]] virtual bool Write(const T& sample) = 0;
  virtual WriterStatus Status() = 0;
};

template <typename T>
class Reader {
 public:
  virtual ~Reader() = default;
  /// Takes the oldest unread sample into `out`; false when there is none. Does not block.
  /// For State and Command it does not allocate.
  [[nodiscard]] virtual bool Take(T& out) = 0;
  /// The same, and who wrote the sample.
  [[nodiscard]] virtual bool Take(T& out, SampleInfo& info) = 0;
  /// Blocks until an unread sample is available (true) or `timeout` passes (false).
  [[nodiscard]] virtual bool Wait(std::chrono::nanoseconds timeout) = 0;
  virtual ReaderStatus Status() = 0;
};

/// Which samples a reader takes. Every topic is keyed by bicycle_id and a domain may carry
/// many bicycles: a reader for one of them has the middleware drop the others' samples before
/// they reach its cache — no wake-up of the thread waiting on it, no copy. Cyclone DDS filters
/// on a topic entity of the reader's own; Fast DDS through a content-filtered topic (whose
/// filter Fast DDS writers also apply, so they do not even send the others' samples to it).
struct ReaderFilter {
  std::optional<std::uint32_t> bicycle_id;  ///< only this bicycle's samples; empty: all
  /// The taker needs each sample's writer (Take(out, info)) on a real-time thread: the reader
  /// names writers as they match, on a thread of its own, so that Take does not look them up
  /// (Cyclone DDS names a sample's writer by a local handle whose GUID lookup allocates and
  /// locks; Fast DDS's handle is the GUID and needs nothing).
  bool name_writers_ahead = false;
  /// The DDS partition the reader is in: "" the default one; a literal name; or a pattern with
  /// `*` and `?` (no `[`, `]`, `\`: Cyclone DDS 0.10 knows only those two), which both vendors
  /// match against a literal writer's partition alike. A pattern does not match the default
  /// partition alike (Cyclone DDS: `*` does, Fast DDS: it does not), so a fleet keeps every
  /// endpoint out of the default partition.
  std::string partition{};
  /// KEEP_LAST depth per instance instead of the topic's (0: the topic's). History is not a
  /// matched QoS: a reader that may be late to take (a monitor on a busy host, not real time)
  /// keeps more of each bicycle's best-effort stream than the topic's 1 rather than losing
  /// the older sample to the newer one.
  std::int32_t history_depth = 0;
  /// Request the topic's deadline, so that Status() counts missed ones (the monitor's view).
  /// false: no deadline (it matches every writer's offer) and no middleware timer renewed by
  /// every sample, for a reader whose taker keeps its own time (a controller's or a plant's
  /// loop: Cyclone DDS's timed-event thread woke 100 times a second per reader for it).
  bool request_deadline = true;
};

/// The KEEP_LAST depth a reader of `topic` gets under `filter` (both backends ask here):
/// the topic's, or filter.history_depth in 1..kMaxReaderHistoryDepth. BusError for a depth
/// out of range or for one on a topic with a sample size limit, whose readers' memory is
/// bounded by sample count (topics.h, max_sample_bytes).
std::int32_t ReaderHistoryDepth(const TopicQos& topic, const ReaderFilter& filter);
inline constexpr std::int32_t kMaxReaderHistoryDepth = 64;

/// `riderless/bicycle/<id>`: the partition of one bicycle's endpoints (Partitions::kPerBicycle).
std::string BicyclePartition(std::uint32_t bicycle_id);
/// `riderless/bicycle/*`: the pattern of a reader of every bicycle.
inline constexpr const char* kFleetPartition = "riderless/bicycle/*";

/// The options a writer or reader is created with under `mode` (Participant::CreateWriter and
/// CreateReader apply them): an explicit partition stays; with kPerBicycle a writer goes to
/// its bicycle's partition (BusError if it names no bicycle), a reader of one bicycle to that
/// bicycle's, a reader of all to kFleetPartition.
WriterOptions PartitionedWriter(Partitions mode, WriterOptions options);
ReaderFilter PartitionedReader(Partitions mode, ReaderFilter filter);

/// Throws BusError unless `name` is a partition a writer (`for_writer`) or a reader may be in,
/// as above: at most 128 printable ASCII characters.
void ValidatePartition(const std::string& name, bool for_writer);

/// A DDS domain participant of one vendor.
class Participant {
 public:
  virtual ~Participant() = default;

  Middleware middleware() const { return options_.middleware; }
  const BusOptions& options() const { return options_; }

  template <typename T>
  std::unique_ptr<Writer<T>> CreateWriter(const WriterOptions& options = {}) {
    return DoCreateWriter(static_cast<const T*>(nullptr), PartitionedWriter(options_.partitions, options));
  }
  template <typename T>
  std::unique_ptr<Reader<T>> CreateReader(const ReaderFilter& filter = {}) {
    return DoCreateReader(static_cast<const T*>(nullptr), PartitionedReader(options_.partitions, filter));
  }

 protected:
  explicit Participant(BusOptions options) : options_(std::move(options)) {}

#define RIDERLESS_BUS_DECLARE(T)                                         \
  virtual std::unique_ptr<Writer<T>> DoCreateWriter(const T* tag, const WriterOptions& o) = 0; \
  virtual std::unique_ptr<Reader<T>> DoCreateReader(const T* tag, const ReaderFilter& f) = 0;
  RIDERLESS_BUS_MESSAGES(RIDERLESS_BUS_DECLARE)
#undef RIDERLESS_BUS_DECLARE

 private:
  BusOptions options_;
};

/// Creates a participant on `options.domain_id` with the chosen vendor and network setup.
/// Throws BusError with what failed and what to check.
std::unique_ptr<Participant> CreateParticipant(const BusOptions& options);

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// CLOCK_MONOTONIC in ns: the clock of every *_time_ns field.
std::int64_t MonotonicNowNs();

}  // namespace riderless::bus
