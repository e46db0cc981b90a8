#pragma once

// One DDS domain id per integration test, so `ctest -j` never mixes two tests' traffic.
// An enum numbers them, which makes a clash impossible; add new tests at the end. Tests
// with several cases (the four vendor pairings) take a block of ids.

namespace riderless::testing {

inline constexpr int kPairings = 4;

enum TestDomain : int {
  kDomainCrossVendorTopics = 20,                       // +pairing
  kDomainCrossVendorRoundTrip = kDomainCrossVendorTopics + kPairings,
  kDomainBusProbeBadInput = kDomainCrossVendorRoundTrip + kPairings,
  kDomainClosedLoop = kDomainBusProbeBadInput + 1,     // +pairing
  kDomainMonitorProcess = kDomainClosedLoop + kPairings,  // +vendor combination (2)
  kDomainMonitorBadInput = kDomainMonitorProcess + 2,
  kDomainBenchRun = kDomainMonitorBadInput + 1,          // +case (4)
  kDomainSlap = kDomainBenchRun + 4,                   // +pairing
  kDomainUncontrolled = kDomainSlap + kPairings,
  kDomainLiveSwap = kDomainUncontrolled + 1,
  kDomainControllerRestart = kDomainLiveSwap + 1,
  kDomainGainsPushBadInput = kDomainControllerRestart + 1,
  kDomainMultiHost = kDomainGainsPushBadInput + 1,    // +pairing
  kDomainMultiHostIsolation = kDomainMultiHost + kPairings,
  kDomainMonitorSystem = kDomainMultiHostIsolation + 1,  // +case (4)
  kDomainControllerInput = kDomainMonitorSystem + 4,  // +case (2)
  kDomainManyBicycles = kDomainControllerInput + 2,
  kDomainRunInterrupted = kDomainManyBicycles + 1,
  kDomainBusFilter = kDomainRunInterrupted + 1,  // +pairing
  kDomainNextFree = kDomainBusFilter + kPairings,

  // Issue 15 (live view), explicit ids in its range 155..169.
  kDomainLiveMetrics = 155,
  kDomainLiveDashboard = 156,
  kDomainEcho = 157,          // +vendor (2)
  kDomainTopics = 159,
  kDomainStockCyclone = 160,  // 160, 161 (network vendor), 166 (+6)
  kDomainServiceMetrics = 162,  // HTTP ports of 162..165 too
};

}  // namespace riderless::testing
