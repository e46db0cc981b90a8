#pragma once

// riderless-bench-link (issue 26, item 7): the paper's run through the real services across a
// grid of links — one-way delay × loss, jitter a share of the delay — in every vendor pairing,
// plain, with the controller's --predict, and with a schedule designed for a delay
// (`riderless-synth --delay-ms`, variant "designed"); each point one `riderless run --mode lockstep
// --link SPEC`, where the link is the only latency the bicycle feels. Drawn as the region
// where the bicycle stays up, against the schedule's delay margin. Private to bench/.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riderless::bench {

struct SweepOptions {
  std::vector<double> delays_ms = {0, 10, 20, 30, 40, 50, 60, 70, 80, 90, 100};  ///< one way
  std::vector<double> losses = {0, 0.05, 0.1, 0.2};
  double jitter_fraction = 0.25;  ///< jitter = this × delay
  double burst = 3;
  std::vector<std::string> pairings = {"cyclonedds:cyclonedds", "cyclonedds:fastdds",
                                       "fastdds:cyclonedds", "fastdds:fastdds"};
  std::vector<std::string> variants = {"plain", "predict"};
  std::string scenario = "paper-controlled";
  std::string gains;  ///< the controllers' schedule; empty: the shipped one
  /// Variant "designed": the schedule of `riderless-synth --delay-ms` the controller runs
  /// (plain, no --predict); required when the variant is listed.
  std::string delay_design;
  int domain = 0;
  double staleness_budget_ms = 310;  ///< the plant's: wide, so the loop's own limit shows
};

struct SweepPoint {
  std::string pairing, variant;
  double delay_ms = 0, loss = 0;
  bool up = false;
  double phi_max_deg = 0, latency_p99_ms = 0;
  int exit_code = 0;
};

/// Runs every point (`riderless` from this executable's folder); `progress` after each.
std::vector<SweepPoint> RunSweep(const SweepOptions& o, void (*progress)(const SweepPoint&));

/// The delay margin of the schedule at the scenario's slowest speed, ms (round trip); of the
/// variant "designed"'s schedule with `designed`.
double SweepMarginMs(const SweepOptions& o, bool designed = false);

/// `designed_margin_ms` < 0: no "designed" variant (the key is left out).
nlohmann::json SweepJson(const SweepOptions& o, const std::vector<SweepPoint>& points, double margin_ms,
                         double designed_margin_ms = -1);

/// One panel per pairing: delay against loss, each point up or fallen, plain and predicted
/// apart, the margin's one-way half as a line (and the designed schedule's). PNG or SVG by
/// extension.
void DrawSweep(const std::vector<SweepPoint>& points, const SweepOptions& o, double margin_ms,
               double designed_margin_ms, const std::string& path);

}  // namespace riderless::bench
