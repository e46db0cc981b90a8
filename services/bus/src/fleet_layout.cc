#include "riderless/bus/fleet_layout.h"

#include <algorithm>
#include <chrono>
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

double FleetPhaseMs(const FleetLayout& l, int id) {
  RequireInFleet(l, id);
  const double period_ms = std::chrono::duration<double, std::milli>(kControlPeriod).count();
  return period_ms * (id - 1) / l.bicycles;
}

std::int32_t FleetMaxParticipantIndex(const FleetLayout& l) {
  return std::min(FleetParticipants(l) + kFleetToolIndices, kMaxParticipantIndex + 1) - 1;
}

std::int32_t FleetParticipantIndex(const FleetLayout& l, FleetRole role, int id) {
  if (FleetParticipants(l) > kMaxParticipantIndex + 1) {
    throw std::invalid_argument(std::to_string(FleetParticipants(l)) +
                                " participants: more than a host has participant indices (120)");
  }
  const int monitor = FleetMaxParticipantIndex(l) + 1 - FleetParticipants(l);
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
