#pragma once

/// @file
/// The report of a measurement run: JSON (the contract in bench/README.md), a per-cycle CSV
/// and a picture of the distributions (gnuplot: PNG, SVG, or an HTML page around the SVG).

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/bench/baselines.h"
#include "riderless/bench/measurement.h"

namespace riderless::bench {

struct Baselines {
  bool ran = false;  ///< false: --no-baselines
  BaselineResult ddsperf;
  BaselineResult cyclictest;
  /// The raw-API round trip (bench/raw/) per pairing ("fastdds:cyclonedds", ...).
  std::map<std::string, BaselineResult> raw;
};

/// The whole report. Top-level figures are those of the only run, or of all runs pooled
/// when there are several (then "pooled": true); "runs" always lists each pairing.
nlohmann::ordered_json MakeReport(const std::vector<Measurement>& runs, const Baselines& b,
                                  const nlohmann::ordered_json& setup);

/// One line per cycle: pairing,cycle,scheduled_ms,jitter_us,latency_us,miss,skipped.
void WriteCsv(const std::string& path, const std::vector<Measurement>& runs);

/// Draws latency and jitter distributions (histograms, percentile curves, latency over the
/// run) with the baselines marked. The format follows the extension: .png, .svg or .html.
/// Returns "" on success, else why not (gnuplot missing, unknown extension, ...).
std::string WritePlot(const std::string& path, const std::vector<Measurement>& runs,
                      const nlohmann::ordered_json& report);

}  // namespace riderless::bench
