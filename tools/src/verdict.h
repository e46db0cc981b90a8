#pragma once

/// @file
/// What `riderless run` tells a person: did the bicycle do what its scenario expects, in a
/// dozen lines, and the exit status that says the same to a script.
///
/// The judge reads only the run's JSON summary (the one `--json` prints), so a summary saved
/// from an earlier run can be judged again the same way.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riderless::tools {

/// Exit statuses of `riderless run` (also in its --help).
inline constexpr int kRunAsExpected = 0;  ///< the run did what its scenario expects
inline constexpr int kRunFailed = 1;      ///< a controlled run fell, the monitor ended at
                                          ///< ERROR/STALE, or a service failed
inline constexpr int kRunInterrupted = 130;  ///< Ctrl-C (128 + SIGINT)

struct RunVerdict {
  int exit_code = kRunAsExpected;
  bool controlled = true;  ///< the scenario ran with a controller (so it should stay up)
  bool fallen = false;
  /// Why the exit code is not 0, one sentence each ("the controlled bicycle fell at 3.70 s").
  std::vector<std::string> failures;
  /// The monitor's level at the end of the run: the worst over every rule and subject of the
  /// last level each one reported ("OK" if none, "" without a monitor).
  std::string monitor_end_level;

  nlohmann::json ToJson() const;
};

/// Judges a `riderless run` summary: {"scenario", "plant", "controller", "monitor",
/// "monitor_events", "exit_codes", "interrupted", ...}. An uncontrolled run is expected to
/// fall, so its fall and the monitor's roll alarm about it are not failures; a lockstep run's
/// timing alarms (deadline, liveness) are listed but not failures (MonitorEndLevel).
RunVerdict JudgeRun(const nlohmann::json& summary);

/// The human verdict: a headline (scenario, upright or fell and when, as expected or not)
/// and about ten aligned lines: vendors, roll, torque, latency, periods, monitor, schedule,
/// exit status.
std::string FormatVerdict(const nlohmann::json& summary, const RunVerdict& verdict);

/// The monitor's level at the end of a run, from its events: for each (bicycle, rule,
/// subject) the level it reported last, and the worst of those in the monitor's order
/// OK < WARN < ERROR < STALE ("OK" when there are none), leaving out the rules named in
/// `ignored` ("roll": an uncontrolled bicycle falls on purpose; "deadline", "liveness": in
/// lockstep time advances with each command, so wall-clock silences and late commands
/// measure the machine's load, not the control system).
std::string MonitorEndLevel(const nlohmann::json& events, const std::vector<std::string>& ignored = {});

}  // namespace riderless::tools
