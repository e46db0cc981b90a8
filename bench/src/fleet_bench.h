#pragma once

/// @file
/// riderless-bench-fleet (issue 28): N bicycles on one domain, a plant and a controller each in
/// their bicycle's partition, the paper's controlled run in real time, on this host or on H
/// network-namespace hosts; per N the cost of one bicycle (CPU and resident memory per
/// process), the time to every bicycle controlled, and its command latency and misses. The
/// figures per N read against N = the first of the list, so that growth with the fleet shows
/// as a ratio; and, with --domains shared,own, against the same N bicycles each on a domain of
/// its own (nothing shared but the machine), so that what sharing the domain costs shows apart
/// from what sharing two cores does.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/process/cpu_placement.h"

namespace riderless::bench {

struct FleetBenchOptions {
  std::vector<int> bicycles{1, 12};
  double duration_s = 20.0;        ///< each plant's run
  std::string middleware = "cyclonedds";
  std::string partitions = "bicycle";
  /// fleet: each process discovers its bicycle's other one only (bus/fleet_layout.h), as
  /// `riderless run --bicycles` starts them; all: every participant index (the default of a
  /// process started by hand).
  bool fleet_discovery = true;
  /// spread: bicycle i's periods start at (i-1)/N of the period (plant --phase-ms), as
  /// `riderless run --bicycles` starts them; free: wherever each plant's start fell.
  bool spread_phases = true;
  /// Each N runs once per entry, in turn: "shared" every bicycle on `domain`; "own" bicycle i
  /// on domain `domain` + i - 1 (the floor: a fleet that shares no DDS domain).
  std::vector<std::string> domains{"shared"};
  /// 1: this host, on loopback. 2..3: that many network namespaces joined by veth to a bridge
  /// (netns_hosts.h); bicycle i's plant on host (i-1) mod H, its controller on the next one, so
  /// that every state and command crosses a link. Needs root.
  int hosts = 1;
  /// Every plant and controller with --rt (SCHED_FIFO, locked memory).
  bool rt = false;
  /// Where on this host's CPUs each bicycle's plant and controller run (cpu_placement.h):
  /// kBicycle as `riderless run --cpus bicycle` places them; kFirstAlone keeps bicycle 1 on a
  /// CPU of its own, so that its cost at N reads against N = 1 with nothing but the domain
  /// shared.
  process::CpuPlacement cpus = process::CpuPlacement::kAny;
  int domain = 0;
  std::string bin_dir;             ///< where riderless-plant and riderless-controller are
};

/// Runs every N of options.bicycles in turn and returns {"runs": [per N], "options": …}.
/// Per N: "cpu_pct" and "rss_kb" per role {"controller": {mean, max, bicycle_1}, "plant": …}
/// sampled over the middle of the run, "discovery_s" (plants started to every plant
/// controlled), "latency_us" {p50_median, p99_median, p99_worst, p99_bicycle_1},
/// "missing_worst", "fallen", "plant_cpus" (the CPUs each plant says it was started on,
/// bicycle 1 first), and "ratio_to_first" {cpu_controller, cpu_controller_bicycle_1,
/// p99_median, p99_bicycle_1} (to the first run of the same "domains"), and on a shared run
/// whose N also ran on own domains "ratio_to_own" (the same four); across hosts
/// "link" {bytes_per_s, packets_per_s, bytes_per_s_per_bicycle}: what the switch carried
/// over the sampling window.
/// Throws std::runtime_error when a run fails.
nlohmann::ordered_json RunFleetBench(const FleetBenchOptions& options);

/// The runs as a table for people.
std::string FormatFleetBench(const nlohmann::ordered_json& result);

}  // namespace riderless::bench
