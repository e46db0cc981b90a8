#pragma once

// One DDS domain id per integration test, so `ctest -j` never mixes two tests' traffic.
// An enum numbers them; ids given explicitly can still clash, so each range notes what it
// lends to another issue. Tests with several cases (the four vendor pairings) take a block.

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
  // Issue 12 (DDS Security), in its block 105..124.
  kDomainSecureClosedLoop = 105,      // +pairing (4)
  kDomainSecureAttacks = 109,
  kDomainSecureRefusals = 110,
  kDomainSecureHandshakeOrder = 111,  // +case (2)
  kDomainSecureBench = 113,
  kDomainSecureRun = 114,
  kDomainReadmeSecurity = 230,  // tests/readme_test.sh security group (a secure fleet: see kDomainFleetRun)
  kDomainSecureTimeZones = 116,  // +zone (3) x pairing (4): 116..127 would pass the block, so
                                 // one domain per zone, the pairings one after the other
  kDomainSecureBundles = 119,
  kDomainSecureRevoked = 120,  // +pairing (4): 120..123
  // Issue 17 (185–199).
  kDomainRunScenarioFile = 185,
  kDomainSecureComparePlain = 186,  // and 187: riderless-bench --compare-plain's plain runs
  // Issue 14 (the operator's view), explicit ids in its range 140–154.
  kDomainVerdict = 140,         // +case (4)
  kDomainRunPlot = 144,
  kDomainReport = 145,
  kDomainInstalled = 146,       // +case (2)
  kDomainReadme = 148,          // ..153: tests/readme_test.sh's groups (tests/CMakeLists.txt)
  kDomainReadmeBench = 229,     // its bench group (a fleet bench: see kDomainFleetRun)
  kDomainReadmePictures = 231,  // its pictures group (a fleet run: see kDomainFleetRun)
  // Issue 16's (explicit, inside its range 170-184 while engineers work at once).
  kDomainBenchLoop = 170,
  kDomainBusAllocation = 173,  // +2 x side (plant, controller) + vendor: 173..176
  kDomainBenchRounds = 177,
  // From here on each engineer's tests take explicit ids in their own range (issue 10: 70–84).
  kDomainGainsCliForcePush = 70,  // gains/tools/cli_test.sh: push --force, nobody listening
  kDomainHostileGains = 71,       // +vendor (2)
  kDomainGainSampleCap = 73,      // +pairing (4): 73..76
  // 77: kDomainFleetRunSecureMixed (issue 28, below); 78..81 kDomainBusNoDeadline; 82..84 free.


  // Issue 28 (a fleet on one domain): explicit ids 65–69, from kDomainNextFree on.
  kDomainBusPartition = 65,  // +pairing: 65..68; 69 the names test's

  // Issue 13 (the hardware gateway through the board emulator): explicit ids in 125–139.
  kDomainHardwareControlled = 125,
  kDomainHardwareSlap = 126,
  kDomainHardwareUncontrolled = 127,
  kDomainHardwareCorrupt = 128,
  kDomainHardwareKilled = 129,
  kDomainHardwareUnplug = 130,
  kDomainHardwareWrongBaud = 131,
  kDomainHardwareRun = 132,
  kDomainReadmeHardware = 133,  // tests/readme_test.sh hardware group (tests/CMakeLists.txt)

  // Issue 11's range, 85–104 (explicit values while engineers work in parallel).
  kDomainOwnershipForeign = 85,  // +pairing
  kDomainOwnershipKill = 89,     // +pairing
  kDomainOwnershipFreeze = 93,   // +pairing
  kDomainFailoverTime = 97,      // +pairing
  kDomainRunStandby = 101,
  kDomainReadmeFailover = 102,  // tests/readme_test.sh failover group (tests/CMakeLists.txt)

  // Issue 15 (live view), explicit ids in its range 155..169.
  kDomainLiveMetrics = 155,
  kDomainLiveDashboard = 156,
  kDomainEcho = 157,          // +vendor (2)
  kDomainTopics = 159,
  kDomainStockCyclone = 160,  // 160, 161 (network vendor), 166 (+6)
  kDomainServiceMetrics = 162,  // HTTP ports of 162..165 too
  kDomainEchoSecure = 167,      // riderless echo and topics with --security
  kDomainReadmeLive = 168,      // tests/readme_test.sh live group (tests/CMakeLists.txt)

  // Issue 25 (the State for the period, the plant's status for the rest): explicit ids 200–204.
  kDomainControllerPlantStatus = 200,

  // Issue 29 (sensors and the estimator), explicit ids in its range 210–219.
  kDomainSensorsPaper = 210,
  kDomainSensorsSpeedScale = 211,
  kDomainSensorsBoardV1 = 212,
  kDomainSensorsBoardSpeed = 213,

  // Issue 24 (command arbitration), explicit ids 220–223 (of its range 220–231; 224–231 went to
  // issue 28's fleets, whose ports must lie outside the ephemeral range).
  kDomainOwnershipFlood = 220,       // +pairing
  kDomainOwnershipOrder = 188,       // +case (2) x pairing (4): 188..195
  kDomainReadmeSoak = 219,           // tests/readme_test.sh soak group (an id issue 29's range left free)
  kDomainOwnershipStock = 214,       // +pairing (214–217: ids issue 29's range left free)

  // Issue 26 (a link like a real one): 178..182.
  kDomainLinkEmulator = 178,  // +pairing
  kDomainLinkLockstep = 182,

  // Issue 28 (a fleet): the three bicycles again, each in its own partition: 205.
  kDomainManyBicyclesPartitioned = 205,
  // A fleet's services take fixed participant indices (bus/fleet_layout.h): on the domains
  // whose RTPS ports lie in Linux's ephemeral range (102–214) another socket can hold one, so
  // the fleets run on 224 and up (the readme groups that run fleets too: 229–231).
  kDomainFleetRun = 224,    // riderless run --bicycles
  kDomainFleetBench = 225,  // riderless-bench-fleet (--domains own: 225, 226; the fleet tests run serially)
  // Issue 26 (a design for a delay).
  kDomainReadmeDelay = 209,  // tests/readme_test.sh delay group (tests/CMakeLists.txt)
  // Issue 28 (a secure fleet).
  kDomainSecureFleet = 227,  // and 228
  kDomainFleetTools = 226,   // riderless echo against a fleet's services
  // Secure deployments live on 0..230 (Fast DDS's governance parser, security/deployment.h);
  // 218's ports (61900 and up) lie above Linux's ephemeral range.
  kDomainFleetRunSecure = 218,  // riderless run --bicycles 12 --security
  // The same of mixed vendors: no secure id above the ephemeral range is left (215-231 taken),
  // and ids up to 100 have their ports below it: one from issue 10's free 77-84.
  kDomainFleetRunSecureMixed = 77,
  // A reader that requests no deadline, per pairing: a suite of its own, so that another
  // case's State writer, run beside it by ctest, does not match its readers.
  kDomainBusNoDeadline = 78,  // +pairing: 78..81
  // The user's CYCLONEDDS_URI in a configured process (three participants: 232 fits 62).
  kDomainCycloneUri = 232,
};

static_assert(kDomainNextFree <= kDomainBusPartition, "issue 28's ids overlap the enum's own");

}  // namespace riderless::testing
