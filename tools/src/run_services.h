#pragma once

// Private to the riderless command: what `riderless run` was asked for, and what each service
// it starts is told from that (its command line's common part; in a fleet its bicycle,
// partition mode and identity), and the security files of them all checked up front.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "riderless/bus/fleet_layout.h"
#include "riderless/process/cpu_placement.h"

namespace riderless::tools {

struct RunOptions {
  std::string scenario = "paper-controlled";
  std::string plant_mw, controller_mw, monitor_mw;
  std::string mode = "realtime";
  std::string gains;
  std::string model;
  std::optional<double> duration;
  std::string record;
  bool record_legs = false;
  bool record_estimate = false;
  std::string link_spec;  ///< --link: the plant's commands through a modelled link
  std::optional<double> staleness_budget_ms;
  std::string plot;
  int domain = 0;
  bool json = false;
  bool no_monitor = false;
  bool no_controller = false;
  bool standby = false;  ///< a hot standby controller beside the primary
  bool rt = false;
  std::string security;
  bool require_security = false;  // fail closed: no --security, no run
  bool hardware_emulator = false;  // the plant as the gateway to an emulated board on a pty
  int baud = 460800;
  std::vector<std::string> plant_args, controller_args, monitor_args, board_args;
  int bicycles = 1;            ///< --bicycles N: a fleet on one domain (issue 28)
  bool mixed_vendors = false;  ///< with N > 1: the four vendor pairings in turn
  std::string partitions = "bicycle";  ///< with N > 1: every service's --partitions
  /// With N > 1: the time between one bicycle's start and the next's; unset, 0 ms plain and
  /// kSecureFleetStartGapMs with --security (RunFleet says why).
  std::optional<int> start_gap_ms;
  /// --cpus: where each bicycle's plant, controller and standby run on this host's CPUs
  /// (process/cpu_placement.h); the monitor and a board emulator run where they may.
  process::CpuPlacement cpus = process::CpuPlacement::kAny;
};

/// The secure fleet's default gap between bicycles' starts (issue 28, docs/fleet.md).
inline constexpr int kSecureFleetStartGapMs = 500;

/// The fleet `o` runs: per bicycle a plant, a controller and perhaps a standby, and the
/// monitor (bus/fleet_layout.h: its participants, indices and discovery).
bus::FleetLayout FleetLayoutOf(const RunOptions& o);

/// A fleet's identity of `role` for bicycle `id` (0: the monitor of all, one identity):
/// `<role>.<id>`, as `riderless security init --bicycles N` makes them.
std::string FleetIdentity(const std::string& role, int id);

/// What a service of bicycle `id` (0: the monitor of all) taking `role` is told beside
/// Common() in a fleet; nothing for a run of one, whose command lines stay as they were.
std::vector<std::string> FleetArgs(const RunOptions& o, int id, const std::string& role);

/// A service's command line: the executable, its vendor, the domain and the security folder.
std::vector<std::string> Common(const std::string& bin, const std::string& mw, int domain,
                                const std::string& security);

/// Every identity and vendor the run's services take (a fleet's per bicycle).
std::vector<std::pair<std::string, std::string>> SecurityRoles(
    const RunOptions& o, const std::string& plant_mw, const std::string& controller_mw,
    const std::string& monitor_mw, bool controlled);

/// Every service's files checked before any starts: a bad one is this command's error (one
/// line, exit 2), not the services' failures to read. Throws security::SecurityError.
void CheckSecurityUpFront(const RunOptions& o,
                          const std::vector<std::pair<std::string, std::string>>& roles);

}  // namespace riderless::tools
