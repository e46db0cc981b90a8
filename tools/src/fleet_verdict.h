#pragma once

/// @file
/// What `riderless run --bicycles N` tells a person (issue 28): a line per bicycle, judged by
/// the same JudgeRun as a run of one on its own share of the fleet's summary, and one for the
/// fleet, whose exit status is the run's.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "verdict.h"

namespace riderless::tools {

/// A run of one bicycle out of a fleet's summary {"scenario", "mode", "domain", "monitor",
/// "monitor_events", "interrupted", "bicycles": [{"id", "middleware", "plant", "controller",
/// "standby", "exit_codes"}, …]}: that bicycle's services, the shared monitor's summary and
/// exit code, and the monitor's events about that bicycle only.
nlohmann::json BicycleRunSummary(const nlohmann::json& fleet, const nlohmann::json& bicycle);

struct FleetVerdict {
  int exit_code = kRunAsExpected;
  std::vector<RunVerdict> bicycles;  ///< in the order of the summary's "bicycles"
  /// Why the fleet's exit code is not 0: each bicycle's failures ("bicycle 3: …") and the
  /// fleet's own (the monitor did not see every bicycle, or ended at ERROR for the domain).
  std::vector<std::string> failures;
  nlohmann::json ToJson() const;
};

/// Judges every bicycle and the fleet: as expected when every bicycle's run is, the monitor
/// saw all of them, and its domain-wide events (bicycle 0) did not end at ERROR or STALE.
FleetVerdict JudgeFleet(const nlohmann::json& fleet);

/// The human verdict: a headline, one line per bicycle (vendors, upright or fell, roll peak,
/// latency, missing commands, as expected or not), the reasons, the exit status.
std::string FormatFleetVerdict(const nlohmann::json& fleet, const FleetVerdict& verdict);

}  // namespace riderless::tools
