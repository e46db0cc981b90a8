#include "run_services.h"

#include <algorithm>

#include "riderless/bus/fleet_layout.h"
#include "riderless/security/deployment.h"

namespace riderless::tools {


bus::FleetLayout FleetLayoutOf(const RunOptions& o) {
  return {.bicycles = o.bicycles, .standby = o.standby};
}

// A fleet's identity of `role` for bicycle `id` (0: the monitor of all, one identity).
std::string FleetIdentity(const std::string& role, int id) {
  return id == 0 ? role : role + "." + std::to_string(id);
}

// What a service of bicycle `id` (0: the monitor of all) is told beside Common() in a fleet;
// nothing for a run of one, whose command lines stay as they were.
// With --security each is its own identity of the fleet's directory (`security init
// --bicycles N`): `<role>.<id>`, the monitor `monitor`.
std::vector<std::string> FleetArgs(const RunOptions& o, int id, const std::string& role) {
  if (o.bicycles <= 1) return {};
  std::vector<std::string> args = {"--bicycle-id", std::to_string(id), "--partitions", o.partitions};
  if (!o.security.empty()) args.insert(args.end(), {"--identity", FleetIdentity(role, id)});
  // Each service discovers its bicycle's others only, the monitor every index, with room for
  // the tools a user points at the fleet (echo, topics, gains push) (bus/fleet_layout.h).
  const bus::FleetRole r = role == "monitor"      ? bus::FleetRole::kMonitor
                           : role == "plant"      ? bus::FleetRole::kPlant
                           : role == "controller" ? bus::FleetRole::kController
                                                  : bus::FleetRole::kStandby;
  const bus::FleetLayout layout = FleetLayoutOf(o);
  const auto discovery = bus::FleetDiscoveryArgs(layout, r, id);
  args.insert(args.end(), discovery.begin(), discovery.end());
  // Real time: the bicycles' periods take turns on the host's cores.
  if (r == bus::FleetRole::kPlant && o.mode != "lockstep") {
    args.insert(args.end(), {"--phase-ms", std::to_string(bus::FleetPhaseMs(layout, id))});
  }
  return args;
}

std::vector<std::string> Common(const std::string& bin, const std::string& mw, int domain,
                                const std::string& security) {
  std::vector<std::string> argv = {bin, "--middleware", mw, "--domain", std::to_string(domain)};
  if (!security.empty()) argv.insert(argv.end(), {"--security", security});
  return argv;
}

// Every service's files checked before any starts: a bad one is this command's error (one
// line, exit 2), not three services' failures to read.
void CheckSecurityUpFront(const RunOptions& o,
                          const std::vector<std::pair<std::string, std::string>>& roles) {
  try {
    riderless::security::RefusePlainIfRequired(o.require_security, o.security);
  } catch (const riderless::security::SecurityError& e) {
    throw riderless::security::SecurityError(std::string("--require-security: ") + e.what());
  }
  if (o.security.empty()) return;
  riderless::security::CheckOptions check;
  check.domain_id = o.domain;
  for (const auto& [identity, vendor] : roles) {
    riderless::security::CheckIdentity(o.security, identity, vendor, check);
  }
}

// Every identity and vendor the run's services take, for CheckSecurityUpFront.
std::vector<std::pair<std::string, std::string>> SecurityRoles(
    const RunOptions& o, const std::string& plant_mw, const std::string& controller_mw,
    const std::string& monitor_mw, bool controlled) {
  const std::vector<std::string> both = {"cyclonedds", "fastdds"};  // --mixed-vendors
  const auto plant = o.mixed_vendors ? both : std::vector<std::string>{plant_mw};
  const auto controller = o.mixed_vendors ? both : std::vector<std::string>{controller_mw};
  std::vector<std::pair<std::string, std::string>> roles;
  for (int id = 1; id <= o.bicycles; ++id) {
    const auto name = [&](const char* role) {
      return o.bicycles > 1 ? FleetIdentity(role, id) : std::string(role);
    };
    for (const auto& v : plant) roles.emplace_back(name("plant"), v);
    for (const auto& v : controller) {
      if (controlled) roles.emplace_back(name("controller"), v);
      if (controlled && o.standby) roles.emplace_back(name("standby"), v);
    }
  }
  if (!o.no_monitor) roles.emplace_back("monitor", monitor_mw);
  return roles;
}


}  // namespace riderless::tools
