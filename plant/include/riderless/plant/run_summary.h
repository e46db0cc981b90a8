#pragma once

/// @file
/// The end-of-run summary (`--json`), accumulated period by period without allocation.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/stats/latency_histogram.h"

namespace riderless::plant {

/// Accumulates a run. Add*() are **real-time safe**.
class RunSummary {
 public:
  explicit RunSummary(double dt) : dt_(dt) {}

  /// One period: the roll at its start, the command as received, the torque applied, whether
  /// it was saturated (|valid command| > limit).
  void AddPeriod(double phi, double u_cmd, double u_applied, bool saturated) noexcept;
  void AddLate() noexcept { ++late_; }
  void AddMissing() noexcept { ++missing_; }
  void AddRejected() noexcept { ++rejected_; }
  void AddLatency(double us) noexcept {
    latency_.Record(us >= 0 ? static_cast<std::int64_t>(us * 1e3) : 0);  // NaN/negative: 0
  }
  /// The end of the run: final time and roll, fallen or not.
  void Finish(double t_end, double phi_final, bool fallen) noexcept;
  void SetDroppedRows(std::uint64_t n) noexcept { dropped_rows_ = n; }

  /// {"fallen", "t_end", "phi_final_rad", "phi_max_abs_rad", "u_max_abs_Nm", "u_cmd_max_abs_Nm",
  ///  "saturated_s", "late_commands", "missing_commands", "rejected_commands", "periods",
  ///  "dropped_rows", "latency_us": {"p50", "p99", "max"}}
  nlohmann::json ToJson() const;

  bool fallen() const { return fallen_; }
  double t_end() const { return t_end_; }
  double phi_final() const { return phi_final_; }
  double phi_max_abs() const { return phi_max_abs_; }
  double u_max_abs() const { return u_max_abs_; }
  double saturated_s() const { return static_cast<double>(saturated_periods_) * dt_; }
  std::uint64_t periods() const { return periods_; }
  std::uint64_t late() const { return late_; }
  std::uint64_t missing() const { return missing_; }
  std::uint64_t rejected() const { return rejected_; }
  const stats::LatencyHistogram& latency() const { return latency_; }

 private:
  double dt_;
  bool fallen_ = false;
  double t_end_ = 0.0, phi_final_ = 0.0, phi_max_abs_ = 0.0;
  double u_max_abs_ = 0.0, u_cmd_max_abs_ = 0.0;
  std::uint64_t periods_ = 0, saturated_periods_ = 0;
  std::uint64_t late_ = 0, missing_ = 0, rejected_ = 0, dropped_rows_ = 0;
  stats::LatencyHistogram latency_{100'000};  // command latencies, µs bins to 100 ms
};

}  // namespace riderless::plant
