#pragma once

/// @file
/// A distribution of measured durations: every sample kept (a measurement run holds at most
/// a few hundred thousand), exact percentiles by nearest rank, and a histogram on
/// logarithmic bins (latencies span tens of µs to tens of ms). Used by every measurement
/// mode (ping-pong now, the full loop later) and by the report.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace riderless::bench {

/// Log-spaced histogram: `per_decade` bins per factor of ten from `lo_us` up; values below
/// land in the first bin, values above `hi_us` in the last.
struct Histogram {
  std::vector<double> edges_us;         ///< bins+1 edges, ascending
  std::vector<std::uint64_t> counts;    ///< bins
  nlohmann::ordered_json ToJson() const;  ///< {"edges_us": [...], "counts": [...]}
};

class Distribution {
 public:
  void Reserve(std::size_t n) { samples_.reserve(n); }
  void Add(double us) {
    samples_.push_back(us);
    sorted_ = false;
  }
  void Append(const Distribution& other);
  std::size_t count() const { return samples_.size(); }
  bool empty() const { return samples_.empty(); }

  /// Nearest-rank q-quantile (q in [0, 1]); 0 when empty.
  double Percentile(double q) const;
  double Max() const { return Percentile(1.0); }
  double Min() const { return Percentile(0.0); }
  double Mean() const;

  Histogram MakeHistogram(double lo_us = 1.0, double hi_us = 1e6, int per_decade = 10) const;

  /// {"p50", "p90", "p99", "p99_9", "max", "min", "mean", "count"}, µs; null figures when
  /// empty.
  nlohmann::ordered_json ToJson() const;

  /// The samples in insertion order (for CSV and time series).
  const std::vector<double>& samples() const { return samples_; }

 private:
  void Sort() const;
  std::vector<double> samples_;
  mutable std::vector<double> sorted_samples_;
  mutable bool sorted_ = false;
};

}  // namespace riderless::bench
