// riderless run --bicycles N (issue 28): a fleet on one domain, every bicycle's endpoints in
// its own DDS partition, one monitor of all; twelve bicycles of the four vendor pairings in
// real time on this 2-core machine, and what a fleet run refuses.

#include <sched.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

nlohmann::json RunFleet(std::vector<std::string> args, int expected_rc) {
  std::vector<std::string> argv = {BinDir() + "/riderless", "run", "--json"};
  argv.insert(argv.end(), args.begin(), args.end());
  Process run(argv);
  const int rc = run.Wait(100s);
  const auto lines = run.StdoutLines();
  nlohmann::json summary = lines.empty() ? nlohmann::json(nullptr)
                                         : nlohmann::json::parse(lines.back(), nullptr, false);
  // The verdict's reasons first: CI shows only the head of a failure's output, and the whole
  // summary is one long JSON line.
  EXPECT_EQ(rc, expected_rc) << "verdict failures: "
                             << (summary.is_object()
                                     ? summary.value("verdict", nlohmann::json::object())
                                           .value("failures", nlohmann::json::array())
                                           .dump(1)
                                     : std::string("no summary"))
                             << "\n" << run.Describe();
  if (summary.is_discarded()) return nullptr;
  return summary;
}

// What every run of riderless-bench-fleet --json must carry.
void ExpectEveryFigure(const nlohmann::json& r) {
  for (const auto& run : r["runs"]) {
    SCOPED_TRACE("N = " + run["bicycles"].dump() + ", domains " + run["domains"].dump());
    EXPECT_GT(run["cpu_pct"]["controller"]["mean"].get<double>(), 0.0);
    EXPECT_GT(run["cpu_pct"]["plant"]["mean"].get<double>(), 0.0);
    EXPECT_GT(run["rss_kb"]["controller"]["max"].get<double>(), 1000.0);
    EXPECT_GT(run["discovery_s"].get<double>(), 0.0);
    EXPECT_LT(run["discovery_s"].get<double>(), 30.0);
    EXPECT_GT(run["latency_us"]["p99_worst"].get<double>(), 0.0);
    EXPECT_EQ(run["fallen"], 0);
  }
}

TEST(FleetRun, TwelveBicyclesOfMixedVendorsStayUpInRealTime) {
  const auto s = RunFleet({"--bicycles", "12", "--mixed-vendors", "--domain",
                           std::to_string(kDomainFleetRun)},
                          0);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["partitions"], "bicycle");
  EXPECT_EQ(s["participants"], 25);
  EXPECT_EQ(s.value("start_gap_ms", -1), 0);  // plain: every bicycle at once
  ASSERT_EQ(s["bicycles"].size(), 12u) << s.dump(2);
  EXPECT_EQ(s["monitor"]["bicycles"], 12) << s["monitor"].dump(2);
  int pairing = 0;
  for (const auto& b : s["bicycles"]) {
    SCOPED_TRACE("bicycle " + b["id"].dump());
    const auto& p = b["plant"];
    ASSERT_TRUE(p.is_object()) << b.dump(2);
    EXPECT_FALSE(p["fallen"].get<bool>());
    EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.5 * kDeg);
    EXPECT_EQ(p["foreign_commands"], 0) << p.dump(2);
    EXPECT_EQ(b["controller"]["foreign_states"], 0) << b["controller"].dump(2);
    // The four pairings in turn: plant cyclonedds/fastdds, controller likewise.
    const bool plant_fast = pairing / 2 % 2 == 1, controller_fast = pairing % 2 == 1;
    EXPECT_EQ(b["middleware"]["plant"], plant_fast ? "fastdds" : "cyclonedds");
    EXPECT_EQ(b["middleware"]["controller"], controller_fast ? "fastdds" : "cyclonedds");
    pairing = (pairing + 1) % 4;
  }
  EXPECT_EQ(s["verdict"]["exit_code"], 0) << s["verdict"].dump(2);
  for (const auto& v : s["verdict"]["bicycles"]) EXPECT_TRUE(v["as_expected"].get<bool>()) << v.dump();
}

// A secure fleet's key directory (`riderless security init DIR --bicycles 12`: every service
// its own identity), removed however the test ends.
struct FleetKeys {
  explicit FleetKeys(const std::string& tag) : dir(TempFile(tag, "")) {
    Process init({BinDir() + "/riderless", "security", "init", dir, "--bicycles", "12"});
    made = init.Wait(60s) == 0;
    EXPECT_TRUE(made) << init.Describe();
  }
  ~FleetKeys() { std::filesystem::remove_all(dir); }
  std::string dir;
  bool made = false;
};

void ExpectEveryBicycleUp(const nlohmann::json& s) {
  ASSERT_TRUE(s.is_object());
  ASSERT_EQ(s["bicycles"].size(), 12u) << s.dump(2);
  EXPECT_EQ(s["monitor"]["bicycles"], 12) << s["monitor"].dump(2);
  for (const auto& b : s["bicycles"]) {
    SCOPED_TRACE("bicycle " + b["id"].dump());
    ASSERT_TRUE(b["plant"].is_object()) << b.dump(2);
    EXPECT_FALSE(b["plant"]["fallen"].get<bool>());
    EXPECT_EQ(b["plant"]["foreign_commands"], 0) << b["plant"].dump(2);
  }
  EXPECT_EQ(s["verdict"]["exit_code"], 0) << s["verdict"].dump(2);
  for (const auto& v : s["verdict"]["bicycles"]) EXPECT_TRUE(v["as_expected"].get<bool>()) << v.dump();
}

// The same twelve with DDS Security, on the default middleware: each plant meets only its
// controller and the monitor, 36 handshakes. With --rt: on this VM the kernel's DAMON reclaim
// thread takes a core for up to 13 ms every 0.5 s, and the secure fleet's ordinary tasks then
// wait behind it; real-time loops preempt it (docs/fleet.md, "DDS Security").
TEST(FleetRun, TwelveSecureBicyclesStayUpInRealTime) {
  const FleetKeys keys("fleet-secure-12");
  ASSERT_TRUE(keys.made);
  ExpectEveryBicycleUp(RunFleet({"--bicycles", "12", "--security", keys.dir, "--rt", "--domain",
                                 std::to_string(kDomainFleetRunSecure)},
                                0));
}

// And of the four vendor pairings, the monitor on Cyclone DDS: twelve handshakes of a Cyclone
// DDS initiator with a Fast DDS replier beside the pairs' own. Started all at once, one to
// three of them never ended (the monitor never heard that service, STALE) in 8 of 10 runs,
// 250 ms apart in 3 of 13; the secure fleet starts its bicycles 500 ms apart (docs/fleet.md,
// "DDS Security").
TEST(FleetRun, TwelveSecureBicyclesOfMixedVendorsStayUpInRealTime) {
  const FleetKeys keys("fleet-secure-mixed-12");
  ASSERT_TRUE(keys.made);
  const auto s = RunFleet({"--bicycles", "12", "--mixed-vendors", "--monitor-middleware",
                           "cyclonedds", "--security", keys.dir, "--rt", "--domain",
                           std::to_string(kDomainFleetRunSecureMixed)},
                          0);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("start_gap_ms", -1), 500);
  ExpectEveryBicycleUp(s);
}

// A Fast DDS monitor of twelve bicycles: Fast DDS readers keep 10 instances unless told
// otherwise, which lost three bicycles' states (STALE) before the bus set its own limit.
TEST(FleetRun, AFastDdsMonitorWatchesTwelveBicycles) {
  const auto s = RunFleet({"--bicycles", "12", "--monitor-middleware", "fastdds", "--domain",
                           std::to_string(kDomainFleetRun)},
                          0);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["monitor"]["bicycles"], 12) << s["monitor"].dump(2);
  EXPECT_EQ(s["verdict"]["exit_code"], 0) << s["verdict"].dump(2);
  for (const auto& v : s["verdict"]["bicycles"]) EXPECT_TRUE(v["as_expected"].get<bool>()) << v.dump();
}

// A fleet's services discover only their bicycle's others and the monitor; a tool that probes
// every participant index still finds them: both vendors answer a participant that announces
// itself. `riderless echo` of each vendor reads a Cyclone DDS plant (bicycle 2) and a Fast DDS
// one (bicycle 3) while the fleet runs.
TEST(FleetRun, ToolsOfEitherVendorSeeTheBicyclesOfAFleet) {
  Process run({BinDir() + "/riderless", "run", "--json", "--bicycles", "4", "--mixed-vendors",
               "--duration", "20", "--domain", std::to_string(kDomainFleetTools)});
  for (const char* mw : {"cyclonedds", "fastdds"}) {
    for (const char* bicycle : {"2", "3"}) {
      SCOPED_TRACE(std::string(mw) + " echo of bicycle " + bicycle);
      Process echo({BinDir() + "/riderless", "echo", "riderless/state", "--count", "3", "--json",
                    "--bicycle-id", bicycle, "--partitions", "bicycle", "--middleware", mw,
                    "--timeout", "15", "--max-participants", "17", "--domain",
                    std::to_string(kDomainFleetTools)});
      ASSERT_EQ(echo.Wait(30s), 0) << echo.Describe();
      const auto lines = echo.StdoutLines();
      ASSERT_EQ(lines.size(), 3u) << echo.Describe();
      EXPECT_EQ(nlohmann::json::parse(lines.back())["bicycle_id"], std::stoi(bicycle)) << lines.back();
    }
  }
  EXPECT_EQ(run.Wait(60s), 0) << run.Describe();
}

// The CPUs this test may use, ascending: where a placement puts the fleet's processes.
std::vector<int> UsableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  }
  return cpus;
}

// --cpus bicycle: each bicycle's plant and controller run on one CPU, bicycle i on the
// ((i-1) mod C)-th; each service says where it was started, and every bicycle stays up.
TEST(FleetRun, EachBicycleRunsOnItsCpu) {
  const auto cpus = UsableCpus();
  if (cpus.size() < 2) GTEST_SKIP() << "one usable CPU: every placement is the same";
  const auto s = RunFleet({"--bicycles", "3", "--cpus", "bicycle", "--duration", "5", "--domain",
                           std::to_string(kDomainFleetRun)},
                          0);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("cpus", ""), "bicycle");
  ASSERT_EQ(s["bicycles"].size(), 3u) << s.dump(2);
  for (const auto& b : s["bicycles"]) {
    SCOPED_TRACE("bicycle " + b["id"].dump());
    const nlohmann::json on = {cpus[(b["id"].get<std::size_t>() - 1) % cpus.size()]};
    EXPECT_EQ(b["plant"]["rt"]["cpus_allowed"], on) << b["plant"]["rt"].dump();
    EXPECT_EQ(b["controller"]["rt"]["cpus_allowed"], on) << b["controller"]["rt"].dump();
    EXPECT_FALSE(b["plant"]["fallen"].get<bool>());
  }
  EXPECT_EQ(s["verdict"]["exit_code"], 0) << s["verdict"].dump(2);
}

TEST(FleetRun, WhatAFleetRunCannotDoIsRefusedBeforeAnythingStarts) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--bicycles", "40", "--standby"},  // 121 participants
        std::vector<std::string>{"--bicycles", "2", "--hardware-emulator"},
        std::vector<std::string>{"--bicycles", "2", "--plot", "x.png"}}) {
    std::vector<std::string> argv = {BinDir() + "/riderless", "run", "--domain",
                                     std::to_string(kDomainFleetRun)};
    argv.insert(argv.end(), args.begin(), args.end());
    Process run(argv);
    EXPECT_EQ(run.Wait(20s), 2) << run.Describe();
    EXPECT_NE(run.Stderr().find("riderless run: "), std::string::npos) << run.Describe();
  }
  // Domain 232's ports end at participant index 62: thirty bicycles need 69.
  Process high({BinDir() + "/riderless", "run", "--domain", "232", "--bicycles", "30"});
  EXPECT_EQ(high.Wait(20s), 2) << high.Describe();
  EXPECT_NE(high.Stderr().find("which domain 232 has no ports for"), std::string::npos) << high.Describe();
  // A secure fleet runs (secure_fleet_test.cc); a missing directory is refused up front like
  // any run's.
  Process secure({BinDir() + "/riderless", "run", "--domain", std::to_string(kDomainFleetRun),
                  "--bicycles", "2", "--security", "/nonexistent"});
  EXPECT_EQ(secure.Wait(20s), 2) << secure.Describe();
  EXPECT_NE(secure.Stderr().find("/nonexistent: no such directory"), std::string::npos)
      << secure.Describe();
}

// riderless-bench-fleet: per fleet size the figures docs/fleet.md tables, the ratios to the
// first size, and to the same bicycles each on a domain of its own (the floor); every bicycle
// stays up while it measures.
TEST(FleetBench, OneAndTwoBicyclesGiveEveryFigureAndTheRatios) {
  Process bench({BinDir() + "/riderless-bench-fleet", "--bicycles", "1,2", "--duration", "5",
                 "--domains", "shared,own", "--json", "--domain", std::to_string(kDomainFleetBench)});
  ASSERT_EQ(bench.Wait(200s), 0) << bench.Describe();
  const auto lines = bench.StdoutLines();
  ASSERT_FALSE(lines.empty()) << bench.Describe();
  const auto r = nlohmann::json::parse(lines.back());
  ASSERT_EQ(r["runs"].size(), 4u) << r.dump(2);
  ExpectEveryFigure(r);
  // In turn per N: shared, own.
  const std::vector<std::string> order = {"shared", "own", "shared", "own"};
  for (std::size_t i = 0; i < order.size(); ++i) EXPECT_EQ(r["runs"][i]["domains"], order[i]);
  EXPECT_FALSE(r["runs"][0].contains("ratio_to_first"));
  EXPECT_FALSE(r["runs"][1].contains("ratio_to_first"));
  EXPECT_GT(r["runs"][2]["ratio_to_first"]["cpu_controller"].get<double>(), 0.0);
  EXPECT_GT(r["runs"][3]["ratio_to_first"]["cpu_controller"].get<double>(), 0.0);
  for (const int shared : {0, 2}) {
    EXPECT_GT(r["runs"][shared]["ratio_to_own"]["p99_median"].get<double>(), 0.0) << r.dump(2);
  }
  EXPECT_FALSE(r["runs"][1].contains("ratio_to_own"));
}

// --cpus first-alone: bicycle 1 on a CPU of its own, the others on the rest, so that bicycle
// 1's cost at N reads against N = 1 with only the domain shared; each plant says where it ran.
TEST(FleetBench, FirstAloneKeepsBicycleOneOnACpuOfItsOwn) {
  const auto cpus = UsableCpus();
  if (cpus.size() < 2) GTEST_SKIP() << "first-alone needs two usable CPUs";
  Process bench({BinDir() + "/riderless-bench-fleet", "--bicycles", "1,3", "--duration", "5",
                 "--cpus", "first-alone", "--json", "--domain", std::to_string(kDomainFleetBench)});
  ASSERT_EQ(bench.Wait(120s), 0) << bench.Describe();
  const auto lines = bench.StdoutLines();
  ASSERT_FALSE(lines.empty()) << bench.Describe();
  const auto r = nlohmann::json::parse(lines.back());
  EXPECT_EQ(r["options"]["cpus"], "first-alone");
  ASSERT_EQ(r["runs"].size(), 2u) << r.dump(2);
  ExpectEveryFigure(r);
  const nlohmann::json alone = {cpus.back()};
  for (const auto& run : r["runs"]) {
    const auto& on = run["plant_cpus"];
    ASSERT_EQ(on.size(), run["bicycles"].get<std::size_t>()) << run.dump(2);
    EXPECT_EQ(on[0], alone) << run.dump(2);
    for (std::size_t i = 1; i < on.size(); ++i) {
      ASSERT_EQ(on[i].size(), 1u) << run.dump(2);
      EXPECT_NE(on[i], alone) << "bicycle " << i + 1 << " shares bicycle 1's CPU: " << run.dump(2);
    }
    EXPECT_GT(run["cpu_pct"]["controller"]["bicycle_1"].get<double>(), 0.0);
    EXPECT_GT(run["latency_us"]["p99_bicycle_1"].get<double>(), 0.0);
  }
  EXPECT_GT(r["runs"][1]["ratio_to_first"]["cpu_controller_bicycle_1"].get<double>(), 0.0) << r.dump(2);
  // A host of one CPU cannot keep a bicycle alone: refused before any fleet starts.
  Process one({"/usr/bin/taskset", "-c", std::to_string(cpus[0]), BinDir() + "/riderless-bench-fleet",
               "--bicycles", "1", "--cpus", "first-alone", "--domain", std::to_string(kDomainFleetBench)});
  EXPECT_EQ(one.Wait(20s), 2) << one.Describe();
  EXPECT_NE(one.Stderr().find("first-alone needs two usable CPUs"), std::string::npos) << one.Describe();
}

// The same across hosts: two network namespaces joined by veth to a bridge, each bicycle's
// plant on one host and its controller on the other, discovery by unicast to the hosts'
// addresses at the fleet's participant indices.
TEST(FleetBench, TwoBicyclesAcrossTwoHostsGiveEveryFigure) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root for network namespaces";
  Process bench({BinDir() + "/riderless-bench-fleet", "--bicycles", "2", "--duration", "5",
                 "--hosts", "2", "--json", "--domain", std::to_string(kDomainFleetBench)});
  ASSERT_EQ(bench.Wait(90s), 0) << bench.Describe();
  const auto lines = bench.StdoutLines();
  ASSERT_FALSE(lines.empty()) << bench.Describe();
  const auto r = nlohmann::json::parse(lines.back());
  EXPECT_EQ(r["options"]["hosts"], 2);
  ASSERT_EQ(r["runs"].size(), 1u) << r.dump(2);
  ExpectEveryFigure(r);
  // Every bicycle's states and commands crossed the switch: 100 of each a second, > 60 B each.
  EXPECT_GT(r["runs"][0]["link"]["bytes_per_s_per_bicycle"].get<double>(), 2 * 100 * 60.0) << r.dump(2);
  // Nothing of the bench's namespaces is left behind.
  const std::string left = "ip netns list | grep -q 'rl-fleet-" + std::to_string(bench.pid()) + "-'";
  EXPECT_EQ(std::system(left.c_str()), 256) << "namespaces left: " << left;
}

}  // namespace
}  // namespace riderless::testing
