// Many bicycles on one DDS domain: the topics are keyed by bicycle_id, so three plants and
// their three controllers (mixed vendors) share every topic, and one monitor watches them
// all. Each controller must answer its own bicycle only, each plant must take its own
// controller's commands only, and all three must balance as if alone.

#include <signal.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "monitor_metrics.h"
#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

struct Bicycle {
  int id;
  std::string plant_mw, controller_mw;
};

nlohmann::json LastJson(const Process& p) {
  const auto lines = p.StdoutLines();
  if (lines.empty()) throw std::runtime_error("no summary:\n" + p.Describe());
  return nlohmann::json::parse(lines.back());
}

// Three bicycles of mixed vendors on `domain_id`, every process with `partitions`
// (--partitions), watched by one monitor of all of them: each balances on its own.
void ThreeBicyclesBalanceIndependently(int domain_id, const std::string& partitions) {
  const std::string domain = std::to_string(domain_id);
  const std::vector<Bicycle> bicycles = {
      {1, "fastdds", "cyclonedds"}, {2, "cyclonedds", "fastdds"}, {3, "cyclonedds", "cyclonedds"}};
  const std::string gains = SourceDir() + "/gains/schedules/paper-prototype.json";

  const int port = MonitorHttpPort(domain_id);  // /metrics: whom the monitor hears
  Process monitor({BinDir() + "/riderless-monitor", "--domain", domain, "--bicycle-id", "0",
                   "--partitions", partitions, "--lockstep", "--json", "--http",
                   "127.0.0.1:" + std::to_string(port)});
  // Plants first: each waits for its controller (the handshake), and meanwhile the monitor
  // discovers them, so it sees every run whole — a lockstep run lasts a fraction of a
  // second, about as long as Fast DDS → Cyclone discovery takes.
  std::vector<std::unique_ptr<Process>> controllers, plants;
  for (const auto& b : bicycles) {
    plants.push_back(std::make_unique<Process>(std::vector<std::string>{
        BinDir() + "/riderless-plant", "--middleware", b.plant_mw, "--domain", domain,
        "--partitions", partitions, "--bicycle-id", std::to_string(b.id), "--scenario",
        "paper-controlled", "--mode", "lockstep", "--json"}));
  }
  // Each repeats its first state until its controller answers: the monitor has found a plant
  // once it counts a state of that bicycle.
  ASSERT_TRUE(WaitUntil(
      [&] {
        for (const auto& b : bicycles) {
          if (MonitorMetric(port, "riderless_states_received_total", b.id) < 1) return false;
        }
        return true;
      },
      60s, "the monitor never heard all three plants", 50ms))
      << monitor.Describe();
  for (const auto& b : bicycles) {
    controllers.push_back(std::make_unique<Process>(std::vector<std::string>{
        BinDir() + "/riderless-controller", "--middleware", b.controller_mw, "--domain", domain,
        "--partitions", partitions, "--bicycle-id", std::to_string(b.id), "--gains", gains,
        "--json"}));
  }
  std::vector<nlohmann::json> plant_summary;
  for (auto& p : plants) {
    ASSERT_EQ(p->Wait(90s), 0) << p->Describe();
    plant_summary.push_back(LastJson(*p));
  }
  if (partitions == "bicycle") {
    // Whoever watches one bicycle of the fleet reads that bicycle's health from the monitor of
    // all (it publishes in each bicycle's partition; reliable, transient-local), through the
    // other vendor.
    Process echo({BinDir() + "/riderless", "echo", "riderless/health", "--middleware", "fastdds",
                  "--domain", domain, "--partitions", "bicycle", "--bicycle-id", "2", "--count",
                  "1", "--json", "--timeout", "20"});
    ASSERT_EQ(echo.Wait(40s), 0) << echo.Describe() << monitor.Describe();
    ASSERT_FALSE(echo.StdoutLines().empty()) << echo.Describe();
    EXPECT_EQ(nlohmann::json::parse(echo.StdoutLines().back())["bicycle_id"], 2) << echo.Stdout();
  }
  ::kill(monitor.pid(), SIGINT);
  for (auto& c : controllers) ::kill(c->pid(), SIGINT);
  for (auto& c : controllers) ASSERT_EQ(c->Stop(SIGINT, 5s), 0) << c->Describe();
  monitor.Stop(SIGINT, 5s);

  for (std::size_t i = 0; i < bicycles.size(); ++i) {
    SCOPED_TRACE("bicycle " + std::to_string(bicycles[i].id));
    const auto& p = plant_summary[i];
    EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
    EXPECT_EQ(p["missing_commands"], 0) << p.dump(2);
    EXPECT_EQ(p["late_commands"], 0) << p.dump(2);
    EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);
    EXPECT_LE(p["u_max_abs_Nm"].get<double>(), 1.5) << p.dump(2);

    const auto c = LastJson(*controllers[i]);
    // The middleware kept the other bicycles' states from it (its reader filters by
    // bicycle, whichever vendor wrote them), and it answered every one of its own: one
    // command per state, its own plant's periods (plus the handshake's and the end's). The
    // handshake goes on for 0.5 s after the first answer (a standby found first must not keep
    // the loop, docs/failover.md): 50 periods of state 0 more.
    EXPECT_EQ(c["foreign_states"], 0) << c.dump(2);
    EXPECT_EQ(c["commands"], c["states"]) << c.dump(2);
    EXPECT_GE(c["states"].get<int>(), p["periods"].get<int>()) << c.dump(2);
    EXPECT_LE(c["states"].get<int>(), p["periods"].get<int>() + 50 + 20) << c.dump(2);
    EXPECT_EQ(c["plant_runs_ended"], 1) << c.dump(2);
  }
  const auto m = LastJson(monitor);
  EXPECT_EQ(m["bicycles"], 3) << m.dump(2);
  // One Health writer in all, or the watched (fleet's) one and one per bicycle's partition.
  EXPECT_EQ(m["health_writers"], partitions == "bicycle" ? 4 : 1) << m.dump(2);
  EXPECT_EQ(m["health_overflowed"], 0) << m.dump(2);
  // The ends of the three runs are orderly: the monitor saw each, and nothing after them
  // (nor about the bus once all three had ended) is an alarm.
  std::vector<nlohmann::json> events;
  for (const auto& line : monitor.StdoutLines()) events.push_back(nlohmann::json::parse(line));
  const auto end = EventsAfterTheEnd(events, {1, 2, 3});
  EXPECT_TRUE(end.not_ended.empty()) << monitor.Stdout();
  EXPECT_TRUE(end.alarms.empty()) << nlohmann::json(end.alarms).dump(2);
}

TEST(ManyBicycles, ThreeBicyclesOnOneDomainBalanceIndependently) {
  ThreeBicyclesBalanceIndependently(kDomainManyBicycles, "default");
}

// Issue 28: each plant and controller in its bicycle's partition, the monitor in the fleet's
// pattern, across both vendors (a literal writer against a pattern reader matches alike).
TEST(ManyBicycles, EachInItsOwnPartitionAndTheMonitorWatchingAllAcrossVendors) {
  ThreeBicyclesBalanceIndependently(kDomainManyBicyclesPartitioned, "bicycle");
}

}  // namespace
}  // namespace riderless::testing
