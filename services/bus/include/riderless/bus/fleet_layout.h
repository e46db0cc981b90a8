#pragma once

/// @file
/// Where each service of a fleet on one host sits in discovery, and each bicycle in the
/// control period (issue 28, docs/fleet.md).
///
/// Discovery.
/// RTPS discovery is all to all: every participant announces itself to every participant
/// index it probes, and with DDS Security every pair of participants that meet authenticates,
/// P(P-1)/2 handshakes of public-key arithmetic for P participants, although partitions keep
/// their endpoints apart. A fleet's services take fixed participant indices instead, and each
/// names only the few it works with: a bicycle's plant, controller and standby each other and
/// the monitor, which probes every index. Discovery per bicycle is then constant and the
/// fleet's grows as N, not N². Tools take the lowest free indices and probe every one; both
/// vendors answer a participant that announces itself (Cyclone at once, Fast DDS 2.9 at its
/// next announcement), so they find the bicycles without being named. The fleet sits at the
/// top of the range, so that a tool already on the domain holds no index the fleet needs.
/// (The monitor is named rather than found: a plant that started after the monitor's last
/// announcement, Cyclone's every 8 s, would otherwise end a short run unseen.)
///
/// The period. Plants started one after another begin their 10 ms periods wherever their
/// handshakes happened to end, and bicycles whose periods start together queue for the
/// host's cores: each plant's state, its controller's answer and the command back are three
/// wake-ups, and a dozen bicycles at one instant on two cores wait for each other. Bicycle i
/// of N starts its periods (i−1)/N of a period after bicycle 1's instead, on the host's
/// monotonic clock (plant --phase-ms), so that their round trips take turns.

#include <cstdint>
#include <string>
#include <vector>

#include "riderless/bus/options.h"

namespace riderless::bus {

enum class FleetRole { kMonitor, kPlant, kController, kStandby };

struct FleetLayout {
  int bicycles = 1;      ///< ids 1..bicycles
  bool standby = false;  ///< a standby controller per bicycle
};

/// The fleet's participants: per bicycle a plant, a controller and perhaps a standby, and
/// the monitor.
int FleetParticipants(const FleetLayout& layout);

/// Indices below the fleet's for the tools a user points at it (echo, topics, gains push),
/// as far as the 120 per host allow.
inline constexpr int kFleetToolIndices = 8;

/// The most participants a fleet has on one host and domain: RTPS numbers 120 (0..119,
/// options.h) and a fleet leaves the highest free (a Cyclone DDS 0.10 tool probes 0..M−1).
inline constexpr int kMaxFleetParticipants = kMaxParticipantIndex;

/// The highest participant index of the fleet: every service's `--max-participants`, and
/// what a tool pointed at the fleet needs to find every bicycle.
std::int32_t FleetMaxParticipantIndex(const FleetLayout& layout);

/// The participant index of `role` of bicycle `id` (1..bicycles; any for the monitor), at
/// the top of 0..FleetMaxParticipantIndex − 1: the monitor first, then bicycle by bicycle.
/// Throws std::invalid_argument for an id outside the fleet, or a fleet of more than 119.
std::int32_t FleetParticipantIndex(const FleetLayout& layout, FleetRole role, int id);

/// The indices `role` of bicycle `id` sends discovery to: the monitor and the other
/// services of its bicycle. Empty for the monitor, which probes every index.
std::vector<std::int32_t> FleetPeerIndices(const FleetLayout& layout, FleetRole role, int id);

/// The same as bus command-line options (AddBusOptions): `--max-participants M
/// --participant-index K` and, but for the monitor, `--peer-indices a,b,...`.
std::vector<std::string> FleetDiscoveryArgs(const FleetLayout& layout, FleetRole role, int id);

/// A warning for a fleet on `domain` whose ports (indices 0..max_index) lie in this host's
/// ephemeral range (/proc/sys/net/ipv4/ip_local_port_range; Linux's 32768–60999 holds the
/// ports of domains 102–214): any socket bound to port 0 can take one of a fleet's fixed
/// ports, and the service at that index then cannot start. Empty when they do not.
std::string FleetPortsWarning(std::int32_t domain, std::int32_t max_index);

/// Bicycle `id`'s period phase in a fleet of `layout.bicycles`, ms in [0, 10): (id−1)/N of
/// the period. Throws std::invalid_argument for an id outside the fleet.
double FleetPhaseMs(const FleetLayout& layout, int id);

}  // namespace riderless::bus
