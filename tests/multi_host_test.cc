// Services on separate hosts: plant and controller in two network namespaces joined by a
// veth link, discovering each other by unicast to the other's address (the deployment
// configuration of deploy/README.md), for each vendor pairing.

#include <signal.h>

#include <chrono>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "netns.h"
#include "pairings.h"
#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

class MultiHost : public ::testing::TestWithParam<Pairing> {};

TEST_P(MultiHost, PlantAndControllerOnTwoHostsBalanceTheBicycle) {
  if (!NetnsPair::Available()) GTEST_SKIP() << "needs root for network namespaces";
  const Pairing p = GetParam();
  NetnsPair hosts("mh" + std::to_string(p.index));
  const std::string domain = std::to_string(kDomainMultiHost + p.index);
  Process controller(hosts.InB({BinDir() + "/riderless-controller", "--middleware", p.second,
                                "--domain", domain, "--interface", NetnsPair::kAddressB,
                                "--peers", NetnsPair::kAddressA, "--json", "--gains",
                                SourceDir() + "/gains/schedules/paper-prototype.json"}));
  Process plant(hosts.InA({BinDir() + "/riderless-plant", "--middleware", p.first, "--domain",
                           domain, "--interface", NetnsPair::kAddressA, "--peers",
                           NetnsPair::kAddressB, "--scenario", "paper-controlled", "--mode",
                           "lockstep", "--json"}));
  ASSERT_EQ(plant.Wait(60s), 0) << plant.Describe() << controller.Describe();
  controller.Stop(SIGINT, 5s);
  const auto j = nlohmann::json::parse(plant.StdoutLines().back());
  EXPECT_FALSE(j["fallen"].get<bool>()) << j.dump(2);
  EXPECT_EQ(j["missing_commands"], 0) << j.dump(2);
  EXPECT_LT(std::abs(j["phi_final_rad"].get<double>()), 0.2 * kDeg);
  const auto c = nlohmann::json::parse(controller.StdoutLines().back());
  EXPECT_GE(c["commands"].get<int>(), 1050) << c.dump(2);
}

TEST(MultiHost, DefaultConfigurationDoesNotReachAnotherHost) {
  // Out of the box everything is bound to 127.0.0.1: a plant in one namespace must not find
  // a controller in the other.
  if (!NetnsPair::Available()) GTEST_SKIP() << "needs root for network namespaces";
  NetnsPair hosts("iso");
  const std::string domain = std::to_string(kDomainMultiHostIsolation);
  Process controller(hosts.InB({BinDir() + "/riderless-controller", "--domain", domain,
                                "--gains", SourceDir() + "/gains/schedules/paper-prototype.json"}));
  Process plant(hosts.InA({BinDir() + "/riderless-plant", "--domain", domain, "--scenario",
                           "paper-controlled", "--mode", "lockstep", "--wait-for-controller",
                           "3"}));
  EXPECT_EQ(plant.Wait(30s), 1) << plant.Describe();
  EXPECT_NE(plant.Stderr().find("no controller answered"), std::string::npos) << plant.Describe();
  controller.Stop(SIGINT, 5s);
}

INSTANTIATE_TEST_SUITE_P(Pairings, MultiHost, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "plant_", "controller_");
});

}  // namespace
}  // namespace riderless::testing
