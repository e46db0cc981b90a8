// A secure fleet (issue 28): `riderless security init DIR --bicycles N` gives every bicycle's
// plant, controller and standby identities allowed only its own DDS partition, and the
// monitor, operator and bench the fleet's; `riderless run --bicycles N --security DIR` runs
// the fleet on them in all four vendor pairings; a bicycle's key serves that bicycle only
// (both vendors refuse another bicycle's endpoints), and a one-bicycle directory is refused for
// a fleet up front.

#include <signal.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// One fleet's directory of four bicycles and one of a single bicycle, for the whole binary.
class Deployments {
 public:
  static const Deployments& Get() {
    static Deployments d;
    return d;
  }
  std::string fleet, single;

 private:
  Deployments() : fleet(TempFile("secure-fleet", "")), single(TempFile("secure-single", "")) {
    for (const auto& args : {std::vector<std::string>{fleet, "--bicycles", "4"},
                             std::vector<std::string>{single}}) {
      std::vector<std::string> argv = {BinDir() + "/riderless", "security", "init"};
      argv.insert(argv.end(), args.begin(), args.end());
      Process init(argv);
      if (init.Wait(60s) != 0) throw std::runtime_error("security init failed: " + init.Describe());
    }
  }
  ~Deployments() {
    fs::remove_all(fleet);
    fs::remove_all(single);
  }
};

TEST(SecureFleet, TheIdentitiesOfAFleetNameTheirBicyclesPartition) {
  Process check({BinDir() + "/riderless", "security", "check", Deployments::Get().fleet, "--json"});
  ASSERT_EQ(check.Wait(30s), 0) << check.Describe();
  const auto j = nlohmann::json::parse(check.StdoutLines().back());
  int plants = 0;
  for (const auto& id : j["identities"]) {
    const std::string name = id["identity"];
    SCOPED_TRACE(name + " " + id["vendor"].get<std::string>());
    ASSERT_EQ(id["partitions"].size(), 1u);
    if (name.rfind("plant.", 0) == 0) {
      ++plants;
      EXPECT_EQ(id["partitions"][0], "riderless/bicycle/" + name.substr(6));
    } else if (name == "monitor" || name == "operator" || name == "bench") {
      EXPECT_EQ(id["partitions"][0], "riderless/bicycle/*");
    }
  }
  EXPECT_EQ(plants, 8) << "4 bicycles x 2 vendors";
}

// Four bicycles, one per vendor pairing, each service its own identity, in lockstep (the real
// time twelve are measured in docs/fleet.md).
TEST(SecureFleet, FourBicyclesOfMixedVendorsRunOnTheirOwnIdentities) {
  Process run({BinDir() + "/riderless", "run", "--json", "--bicycles", "4", "--mixed-vendors",
               "--mode", "lockstep", "--security", Deployments::Get().fleet, "--domain",
               std::to_string(kDomainSecureFleet)});
  ASSERT_EQ(run.Wait(120s), 0) << run.Describe();
  const auto s = nlohmann::json::parse(run.StdoutLines().back());
  ASSERT_EQ(s["bicycles"].size(), 4u) << s.dump(2);
  EXPECT_EQ(s["monitor"]["bicycles"], 4);
  for (const auto& b : s["bicycles"]) {
    SCOPED_TRACE("bicycle " + b["id"].dump());
    EXPECT_FALSE(b["plant"]["fallen"].get<bool>()) << b.dump(2);
    EXPECT_EQ(b["plant"]["foreign_commands"], 0);
  }
  for (const auto& v : s["verdict"]["bicycles"]) EXPECT_TRUE(v["as_expected"].get<bool>()) << v.dump();
}

// A stolen controller.3 key cannot command bicycle 4: each vendor refuses its endpoints in
// bicycle 4's partition (Cyclone DDS "Not Allowed By Security", Fast DDS a failed reader), and
// the process stops saying so; as bicycle 3 the same key starts.
TEST(SecureFleet, ABicyclesKeyServesThatBicycleOnly) {
  for (const char* mw : {"cyclonedds", "fastdds"}) {
    SCOPED_TRACE(mw);
    auto controller = [&](const char* bicycle) {
      return std::vector<std::string>{BinDir() + "/riderless-controller", "--middleware", mw,
                                      "--domain", std::to_string(kDomainSecureFleet + 1),
                                      "--security", Deployments::Get().fleet, "--identity",
                                      "controller.3", "--partitions", "bicycle", "--bicycle-id",
                                      bicycle};
    };
    Process stolen(controller("4"));
    EXPECT_EQ(stolen.Wait(30s), 1) << stolen.Describe();
    EXPECT_NE(stolen.Stderr().find("riderless-controller: error: "), std::string::npos)
        << stolen.Describe();
    Process own(controller("3"));
    EXPECT_TRUE(WaitUntil([&] { return Printed(own, said::kControllerUp); }, 30s,
                          "controller.3 up as bicycle 3"))
        << own.Describe();
    EXPECT_EQ(own.Stop(SIGINT, 10s), 0) << own.Describe();
  }
}

// A fleet needs a fleet's directory: a one-bicycle one (no partitions, identities without
// numbers) is refused before anything starts, saying how to make the right one.
TEST(SecureFleet, AOneBicycleDirectoryIsRefusedForAFleet) {
  Process run({BinDir() + "/riderless", "run", "--bicycles", "2", "--mode", "lockstep",
               "--security", Deployments::Get().single, "--domain",
               std::to_string(kDomainSecureFleet)});
  EXPECT_EQ(run.Wait(30s), 2) << run.Describe();
  EXPECT_NE(run.Stderr().find("plant.1"), std::string::npos) << run.Describe();
}

}  // namespace
}  // namespace riderless::testing
