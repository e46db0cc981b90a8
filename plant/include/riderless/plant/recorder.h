#pragma once

/// @file
/// Per-period CSV record of a run. The periodic path only copies a row into a preallocated
/// lock-free ring (Record() never blocks and never allocates; a full ring drops the row and
/// counts it); a background thread formats the rows, writes them with whole lines per write
/// and flushes each batch, so a killed run leaves a readable file up to the last batch
/// (≤ one writer interval, 20 ms by default, behind).
///
/// Header, exactly:  t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us
/// SI units and radians; u_cmd is NaN ("nan") for a period with no command. With
/// RecordColumns::kWithLegs (riderless-plant --record-legs) five more columns follow:
///   state_out_us,to_controller_us,compute_us,to_plant_us,period_start_ns,command
/// the latency's legs (CommandSample::Legs), "nan" where not known, the period's start on
/// CLOCK_MONOTONIC as an integer (0 offline), and how the period's command came: fresh, late
/// or missing (as the plant counts them). With RecordLayout::estimate (riderless-plant
/// --record-estimate) seven more columns close the row:
///   phi_hat,delta_hat,phi_dot_hat,delta_dot_hat,v_hat,gyro_bias,gyro_bias_hat
/// the state and speed the plant reported at t (what the State topic carried: with --sensors
/// the estimator's, else the true state again), the gyro's true bias and the estimator's
/// (rad/s; "nan" without the sensor chain). Off, the header is byte-for-byte the one above:
/// the ten-column form is a contract for every reader of records.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "riderless/plant/command_source.h"
#include "riderless/plant/spsc_ring.h"

namespace riderless::plant {

/// One CSV row.
struct RecordRow {
  double t, phi, delta, phi_dot, delta_dot, v, u_cmd, u_applied, t_phi, latency_us;
  double state_out_us, to_controller_us, compute_us, to_plant_us;
  std::int64_t period_start_ns;
  CommandSample::Status command;
  // The estimate columns (RecordLayout::estimate), NaN unless filled.
  static constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
  double phi_hat = kNoValue, delta_hat = kNoValue, phi_dot_hat = kNoValue, delta_dot_hat = kNoValue;
  double v_hat = kNoValue, gyro_bias = kNoValue, gyro_bias_hat = kNoValue;
};

inline constexpr const char* kRecordHeader =
    "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us";
inline constexpr const char* kRecordLegsHeader =
    "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us,"
    "state_out_us,to_controller_us,compute_us,to_plant_us,period_start_ns,command";

inline constexpr const char* kRecordEstimateColumns =
    "phi_hat,delta_hat,phi_dot_hat,delta_dot_hat,v_hat,gyro_bias,gyro_bias_hat";

/// Which columns a record has: the standard ten, or those and the latency's legs.
enum class RecordColumns { kStandard, kWithLegs };

/// A record's whole layout: the columns above, then the estimate's seven if `estimate`.
struct RecordLayout {
  RecordColumns columns = RecordColumns::kStandard;
  bool estimate = false;
};

/// The header line of `layout` (without the newline).
std::string RecordHeader(RecordLayout layout);

class Recorder {
 public:
  /// Opens (truncates) `path`, writes and flushes the header, starts the writer thread.
  /// `capacity` rows of buffer (default 8192: 80 s of 10 ms periods even if the disk stalls).
  /// Throws std::runtime_error naming the path if it cannot be opened.
  explicit Recorder(const std::string& path, RecordColumns columns = RecordColumns::kStandard,
                    std::size_t capacity = 8192,
                    std::chrono::milliseconds writer_interval = std::chrono::milliseconds(20));
  /// As above with the estimate's columns too when `layout.estimate`.
  Recorder(const std::string& path, RecordLayout layout, std::size_t capacity = 8192,
           std::chrono::milliseconds writer_interval = std::chrono::milliseconds(20));
  /// Stop()s.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Queues one row. **Real-time safe**: a copy into the ring; false (counted in dropped())
  /// if the ring is full.
  bool Record(const RecordRow& row) noexcept;

  /// Writes whatever is queued, stops the writer and closes the file. Idempotent. Throws
  /// std::runtime_error if a write failed (disk full...).
  void Stop();

  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  const std::string& path() const { return path_; }

 private:
  void WriterLoop();
  bool Drain();  // false on a write error

  std::string path_;
  RecordLayout layout_;
  int fd_ = -1;
  SpscRing<RecordRow> ring_;
  std::chrono::milliseconds interval_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> dropped_{0}, written_{0};
  std::atomic<bool> failed_{false};
  std::string error_;
  std::thread writer_;
  bool stopped_ = false;
};

/// A record file read back: which columns it has and its rows. Without the legs the legs are
/// NaN, period_start_ns 0, and `command` only kMissing (no command) or kFresh (a standard
/// record cannot tell a late command from a fresh one). Without the estimate its fields are NaN.
struct Record {
  RecordColumns columns = RecordColumns::kStandard;
  bool estimate = false;  ///< the estimate's columns were there
  std::vector<RecordRow> rows;
};

/// Reads a file Recorder wrote. Throws std::runtime_error naming the file and line when it
/// is not one (an unknown header, a malformed row); a last row cut short by a killed run is
/// dropped, as Recorder promises whole lines only.
Record ReadRecordFile(const std::string& path);

/// Limits of a record read back (plant/README.md, "Limits"): 2^22 rows are 11.6 hours at
/// 100 Hz, 256 MiB holds them with the legs; a line is at most 1024 bytes. Over a limit,
/// ReadRecordFile and ParseRecord throw std::runtime_error naming it.
inline constexpr std::size_t kMaxRecordBytes = std::size_t{256} << 20;
inline constexpr std::size_t kMaxRecordRows = std::size_t{1} << 22;

/// As ReadRecordFile, from the text of a record; `source` names it in messages.
Record ParseRecord(std::string_view text, const std::string& source);

/// A period the plant missed, from a record with the legs: its command came late or not at
/// all (`skipped` false, the row's period), or it was skipped after an overrun (`skipped`
/// true: no row, and `start_ns` is the start of the period that overran — what made it run
/// past its end happened in it).
struct RecordedMiss {
  std::int64_t start_ns;
  std::size_t row;  ///< the missed row, or the row that overran
  bool skipped;
  std::int64_t periods_skipped;  ///< with `skipped`: how many
};

/// Every missed period of `record`, in order. Throws std::invalid_argument without the legs.
std::vector<RecordedMiss> MissedPeriods(const Record& record, std::int64_t period_ns);

}  // namespace riderless::plant
