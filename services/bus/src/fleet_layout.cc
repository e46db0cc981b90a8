#include "riderless/bus/fleet_layout.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <stdexcept>

#include "riderless/bus/options.h"
#include "riderless/bus/topics.h"

namespace riderless::bus {
namespace {

int PerBicycle(const FleetLayout& l) { return l.standby ? 3 : 2; }

void RequireInFleet(const FleetLayout& l, int id) {
  if (id < 1 || id > l.bicycles) {
    throw std::invalid_argument("bicycle " + std::to_string(id) + " is not in a fleet of 1.." +
                                std::to_string(l.bicycles));
  }
}

}  // namespace

int FleetParticipants(const FleetLayout& l) { return l.bicycles * PerBicycle(l) + 1; }

std::string FleetPortsWarning(std::int32_t domain, std::int32_t max_index) {
  std::ifstream f("/proc/sys/net/ipv4/ip_local_port_range");
  int low = 0, high = 0;
  if (!(f >> low >> high)) return "";
  const int first = RtpsDiscoveryPort(domain, 0), last = RtpsUserPort(domain, max_index);
  if (last < low || first > high) return "";
  return "domain " + std::to_string(domain) + "'s RTPS ports " + std::to_string(first) + "–" +
         std::to_string(last) + " lie in this host's ephemeral port range " + std::to_string(low) +
         "–" + std::to_string(high) + ": any socket can take one of the fleet's fixed participant "
         "ports, and that service then cannot start. Use a domain of 0–101 or 215–232, or reserve "
         "the ports (sysctl net.ipv4.ip_local_reserved_ports=" + std::to_string(first) + "-" +
         std::to_string(last) + ")";
}

double FleetPhaseMs(const FleetLayout& l, int id) {
  RequireInFleet(l, id);
  const double period_ms = std::chrono::duration<double, std::milli>(kControlPeriod).count();
  return period_ms * (id - 1) / l.bicycles;
}

std::int32_t FleetMaxParticipantIndex(const FleetLayout& l) {
  return std::min(FleetParticipants(l) + kFleetToolIndices, kMaxParticipantIndex);
}

std::int32_t FleetParticipantIndex(const FleetLayout& l, FleetRole role, int id) {
  if (FleetParticipants(l) > kMaxFleetParticipants) {
    throw std::invalid_argument(std::to_string(FleetParticipants(l)) +
                                " participants: more than a fleet has participant indices (119)");
  }
  // The fleet ends one below the highest index: Cyclone DDS 0.10 probes a peer's indices
  // 0..MaxAutoParticipantIndex−1 only (q_addrset.c), and a Cyclone tool would miss index M.
  const int monitor = FleetMaxParticipantIndex(l) - FleetParticipants(l);
  if (role == FleetRole::kMonitor) return monitor;
  RequireInFleet(l, id);
  if (role == FleetRole::kStandby && !l.standby) {
    throw std::invalid_argument("a fleet without standbys has no standby index");
  }
  const int offset = role == FleetRole::kPlant ? 0 : role == FleetRole::kController ? 1 : 2;
  return monitor + 1 + (id - 1) * PerBicycle(l) + offset;
}

std::vector<std::int32_t> FleetPeerIndices(const FleetLayout& l, FleetRole role, int id) {
  if (role == FleetRole::kMonitor) return {};
  std::vector<std::int32_t> peers = {FleetParticipantIndex(l, FleetRole::kMonitor, 0)};
  for (const FleetRole r : {FleetRole::kPlant, FleetRole::kController, FleetRole::kStandby}) {
    if (r == role || (r == FleetRole::kStandby && !l.standby)) continue;
    peers.push_back(FleetParticipantIndex(l, r, id));
  }
  return peers;
}

std::vector<std::string> FleetDiscoveryArgs(const FleetLayout& l, FleetRole role, int id) {
  std::vector<std::string> args = {"--max-participants", std::to_string(FleetMaxParticipantIndex(l)),
                                   "--participant-index", std::to_string(FleetParticipantIndex(l, role, id))};
  const std::vector<std::int32_t> peers = FleetPeerIndices(l, role, id);
  if (peers.empty()) return args;
  std::string list;
  for (const std::int32_t i : peers) list += (list.empty() ? "" : ",") + std::to_string(i);
  args.insert(args.end(), {"--peer-indices", list});
  return args;
}

}  // namespace riderless::bus
