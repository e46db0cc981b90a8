#include "riderless/bus/fleet_layout.h"

#include <fstream>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "riderless/bus/options.h"

namespace riderless::bus {
namespace {

TEST(FleetLayout, EveryServiceHasItsOwnIndexAtTheTopOfTheRange) {
  for (const bool standby : {false, true}) {
    const FleetLayout l{.bicycles = 12, .standby = standby};
    const int max = FleetMaxParticipantIndex(l);
    EXPECT_EQ(max, FleetParticipants(l) + kFleetToolIndices);
    std::set<std::int32_t> seen = {FleetParticipantIndex(l, FleetRole::kMonitor, 0)};
    for (int id = 1; id <= l.bicycles; ++id) {
      for (const FleetRole r : {FleetRole::kPlant, FleetRole::kController, FleetRole::kStandby}) {
        if (r == FleetRole::kStandby && !standby) continue;
        EXPECT_TRUE(seen.insert(FleetParticipantIndex(l, r, id)).second) << "bicycle " << id;
      }
    }
    EXPECT_EQ(static_cast<int>(seen.size()), FleetParticipants(l));
    EXPECT_EQ(*seen.rbegin(), max - 1);  // Cyclone DDS probes up to max − 1
    // The monitor first; the tools take the free indices below it.
    EXPECT_EQ(*seen.begin(), kFleetToolIndices);
    EXPECT_EQ(FleetParticipantIndex(l, FleetRole::kMonitor, 0), kFleetToolIndices);
  }
  // 119 at most: forty bicycles with standbys (121 participants) do not fit.
  EXPECT_EQ(FleetMaxParticipantIndex({.bicycles = 57}), 119);
  EXPECT_EQ(FleetParticipantIndex({.bicycles = 57}, FleetRole::kPlant, 1), 5);  // monitor 4
  EXPECT_THROW(FleetParticipantIndex({.bicycles = 40, .standby = true}, FleetRole::kPlant, 1),
               std::invalid_argument);
}

TEST(FleetLayout, EachServiceNamesTheMonitorAndItsBicyclesOthersOnly) {
  const FleetLayout l{.bicycles = 5, .standby = true};
  const auto plant = FleetParticipantIndex(l, FleetRole::kPlant, 3);
  const auto controller = FleetParticipantIndex(l, FleetRole::kController, 3);
  const auto standby = FleetParticipantIndex(l, FleetRole::kStandby, 3);
  const auto monitor = FleetParticipantIndex(l, FleetRole::kMonitor, 0);
  EXPECT_EQ(FleetPeerIndices(l, FleetRole::kPlant, 3), (std::vector<std::int32_t>{monitor, controller, standby}));
  EXPECT_EQ(FleetPeerIndices(l, FleetRole::kStandby, 3), (std::vector<std::int32_t>{monitor, plant, controller}));
  EXPECT_TRUE(FleetPeerIndices(l, FleetRole::kMonitor, 0).empty());  // it probes every index
  // Two bicycles: 5 participants, indices up to 13; the monitor at 8, the bicycles' at 9..12.
  EXPECT_EQ(FleetDiscoveryArgs({.bicycles = 2}, FleetRole::kController, 2),
            (std::vector<std::string>{"--max-participants", "13", "--participant-index", "12",
                                      "--peer-indices", "8,11"}));
  EXPECT_EQ(FleetDiscoveryArgs({.bicycles = 2}, FleetRole::kMonitor, 0),
            (std::vector<std::string>{"--max-participants", "13", "--participant-index", "8"}));
}

TEST(FleetLayout, AFleetWhosePortsAreEphemeralIsWarnedOf) {
  std::ifstream f("/proc/sys/net/ipv4/ip_local_port_range");
  int low = 0, high = 0;
  ASSERT_TRUE(f >> low >> high);
  const auto domain_of = [](int port) { return (port - 7400) / 250; };
  EXPECT_NE(FleetPortsWarning(domain_of(low) + 1, 32).find("ephemeral port range"), std::string::npos);
  if (domain_of(low) > 1) {
    EXPECT_EQ(FleetPortsWarning(0, 32), "");
  }
  if (domain_of(high) + 1 <= kMaxDomainId) {
    EXPECT_EQ(FleetPortsWarning(domain_of(high) + 1, 32), "");
  }
}

TEST(FleetLayout, PhasesSpreadTheBicyclesOverThePeriod) {
  const FleetLayout l{.bicycles = 4};
  EXPECT_DOUBLE_EQ(FleetPhaseMs(l, 1), 0.0);
  EXPECT_DOUBLE_EQ(FleetPhaseMs(l, 2), 2.5);
  EXPECT_DOUBLE_EQ(FleetPhaseMs(l, 4), 7.5);
  EXPECT_THROW(FleetPhaseMs(l, 5), std::invalid_argument);
  EXPECT_THROW(FleetParticipantIndex(l, FleetRole::kPlant, 0), std::invalid_argument);
  EXPECT_THROW(FleetParticipantIndex(l, FleetRole::kStandby, 1), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::bus
