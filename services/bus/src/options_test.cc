#include "riderless/bus/options.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include "riderless/bus/bus.h"
#include "riderless/security/deployment.h"

namespace riderless::bus {
namespace {

TEST(BusOptions, ParsesMiddlewareNames) {
  EXPECT_EQ(ParseMiddleware("fastdds"), Middleware::kFastDds);
  EXPECT_EQ(ParseMiddleware("cyclonedds"), Middleware::kCycloneDds);
  try {
    ParseMiddleware("opendds");
    FAIL() << "accepted an unknown vendor";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected 'fastdds' or 'cyclonedds'"),
              std::string::npos);
  }
}

TEST(BusOptions, RejectsOutOfRangeDomainAndBadAddresses) {
  BusOptions o;
  o.domain_id = 233;
  EXPECT_THROW(Validate(o), std::invalid_argument);
  o.domain_id = 7;
  EXPECT_NO_THROW(Validate(o));
  o.peers = {"not-an-address"};
  EXPECT_THROW(Validate(o), std::invalid_argument);
  o.peers = {};
  EXPECT_THROW(Validate(o), std::invalid_argument);
}

TEST(BusOptions, CycloneReceiveBuffersAreBounded) {
  // Cyclone keeps every discovery message in its receive buffer until the buffer is full: the
  // buffer's size is how far a service's memory rises between two rollovers.
  const std::string xml = CycloneConfigXml(BusOptions{});
  EXPECT_NE(xml.find("<Sizing><ReceiveBufferSize>262144B</ReceiveBufferSize></Sizing>"),
            std::string::npos)
      << xml;
  EXPECT_EQ(kCycloneReceiveBufferBytes, 256u * 1024);
}

TEST(BusOptions, NamedPeerIndicesAreTheOnlyDiscoveryPortsCycloneIsGiven) {
  BusOptions o;
  o.domain_id = 3;
  EXPECT_NE(CycloneConfigXml(o).find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
  EXPECT_NE(CycloneConfigXml(o).find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos);
  o.participant_index = 4;
  o.peer_indices = {0, 3};
  const std::string xml = CycloneConfigXml(o);
  EXPECT_NE(xml.find("<ParticipantIndex>4</ParticipantIndex>"), std::string::npos) << xml;
  // 7400 + 250 d + 10 + 2 i
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1:8160\"/><Peer address=\"127.0.0.1:8166\"/>"),
            std::string::npos)
      << xml;
  EXPECT_EQ(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos) << xml;
}

TEST(BusOptions, ParticipantIndicesOutOfRangeAreRefused) {
  BusOptions o;
  o.participant_index = 120;
  EXPECT_THROW(Validate(o), std::invalid_argument);
  o.participant_index = 119;
  EXPECT_NO_THROW(Validate(o));
  o.peer_indices = {0, -1};
  EXPECT_THROW(Validate(o), std::invalid_argument);
  // Domain 232's ports end at index 62.
  BusOptions last;
  last.domain_id = 232;
  last.max_participant_index = 62;
  EXPECT_NO_THROW(Validate(last));
  last.max_participant_index = 63;
  EXPECT_THROW(Validate(last), std::invalid_argument);
  CLI::App app{"t"};
  BusOptions parsed;
  AddBusOptions(app, parsed);
  const char* argv[] = {"t", "--participant-index", "5", "--peer-indices", "0,4,6"};
  app.parse(5, const_cast<char**>(argv));
  EXPECT_EQ(parsed.participant_index, 5);
  EXPECT_EQ(parsed.peer_indices, (std::vector<std::int32_t>{0, 4, 6}));
  CLI::App bad{"t"};
  AddBusOptions(bad, parsed);
  const char* argv2[] = {"t", "--peer-indices", "0,400"};
  EXPECT_THROW(bad.parse(3, const_cast<char**>(argv2)), CLI::ValidationError);
}

TEST(BusOptions, CommandLineSetsEveryField) {
  ::unsetenv("RIDERLESS_MIDDLEWARE");
  ::unsetenv("RIDERLESS_DOMAIN");
  CLI::App app{"t"};
  BusOptions o;
  AddBusOptions(app, o);
  const char* argv[] = {"t", "--middleware", "fastdds", "--domain", "42",
                        "--peers", "10.0.0.1,10.0.0.2", "--interface", "10.0.0.1"};
  app.parse(9, const_cast<char**>(argv));
  EXPECT_EQ(o.middleware, Middleware::kFastDds);
  EXPECT_EQ(o.domain_id, 42);
  EXPECT_EQ(o.peers, (std::vector<std::string>{"10.0.0.1", "10.0.0.2"}));
  EXPECT_EQ(o.interface_address, "10.0.0.1");
}

TEST(BusOptions, EnvironmentGivesTheDefaults) {
  ::setenv("RIDERLESS_MIDDLEWARE", "fastdds", 1);
  ::setenv("RIDERLESS_DOMAIN", "17", 1);
  CLI::App app{"t"};
  BusOptions o;
  AddBusOptions(app, o);
  const char* argv[] = {"t"};
  app.parse(1, const_cast<char**>(argv));
  EXPECT_EQ(o.middleware, Middleware::kFastDds);
  EXPECT_EQ(o.domain_id, 17);
  ::setenv("RIDERLESS_MIDDLEWARE", "zenoh", 1);
  CLI::App app2{"t"};
  EXPECT_THROW(AddBusOptions(app2, o), std::invalid_argument);
  ::unsetenv("RIDERLESS_MIDDLEWARE");
  ::unsetenv("RIDERLESS_DOMAIN");
}

TEST(BusOptions, OutOfRangeDomainOnTheCommandLineIsAParseError) {
  ::unsetenv("RIDERLESS_DOMAIN");
  CLI::App app{"t"};
  BusOptions o;
  AddBusOptions(app, o);
  const char* argv[] = {"t", "--domain", "300"};
  EXPECT_THROW(app.parse(3, const_cast<char**>(argv)), CLI::ValidationError);
}

// The options `args` (after the program name) parse to; throws what the parse throws.
BusOptions Parsed(std::vector<const char*> args) {
  args.insert(args.begin(), "t");
  CLI::App app{"t"};
  BusOptions o;
  AddBusOptions(app, o);
  app.parse(static_cast<int>(args.size()), const_cast<char**>(args.data()));
  return o;
}

// Issue 28: --partitions (and $RIDERLESS_PARTITIONS) choose where the endpoints are; the
// default stays the DDS default partition.
TEST(BusOptions, PartitionsFromTheCommandLineOrTheEnvironment) {
  ::unsetenv("RIDERLESS_PARTITIONS");
  ::unsetenv("RIDERLESS_SECURITY");
  EXPECT_EQ(Parsed({}).partitions, Partitions::kDefault);
  EXPECT_EQ(Parsed({"--partitions", "bicycle"}).partitions, Partitions::kPerBicycle);
  ::setenv("RIDERLESS_PARTITIONS", "bicycle", 1);
  EXPECT_EQ(Parsed({}).partitions, Partitions::kPerBicycle);
  ::unsetenv("RIDERLESS_PARTITIONS");
  EXPECT_THROW(Parsed({"--partitions", "fleet"}), CLI::ValidationError);
}

// With --security the partition mode and the permissions must agree, or a vendor would refuse
// every endpoint in its own words: a one-bicycle directory (no <partitions>) serves only the
// default partition, a fleet's (`security init --bicycles`) only --partitions bicycle; each
// mismatch is refused up front, saying what to do.
TEST(BusOptions, ThePartitionModeMustBeWhatThePermissionsAllow) {
  ::unsetenv("RIDERLESS_PARTITIONS");
  ::unsetenv("RIDERLESS_SECURITY");
  const std::string base = ::testing::TempDir() + "partitions-" + std::to_string(::getpid());
  security::InitOptions one;
  one.directory = base + "-one";
  one.roles = {{"plant", {{"riderless/state"}, {"riderless/command"}, {}}, 0}};
  security::InitDirectory(one);
  security::InitOptions fleet;
  fleet.directory = base + "-fleet";
  fleet.roles = {{"plant.1", {{"riderless/state"}, {"riderless/command"}, {BicyclePartition(1)}}, 1}};
  security::InitDirectory(fleet);
  auto refusal = [](std::vector<const char*> args) -> std::string {
    try {
      Parsed(std::move(args));
    } catch (const CLI::ValidationError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(refusal({"--security", one.directory.c_str(), "--identity", "plant"}), "accepted");
  EXPECT_NE(refusal({"--partitions", "bicycle", "--security", one.directory.c_str(), "--identity", "plant"})
                .find("security init DIR --bicycles N"),
            std::string::npos);
  EXPECT_EQ(refusal({"--partitions", "bicycle", "--security", fleet.directory.c_str(), "--identity", "plant.1"}),
            "accepted");
  EXPECT_NE(refusal({"--security", fleet.directory.c_str(), "--identity", "plant.1"}).find("--partitions bicycle"),
            std::string::npos);
  std::filesystem::remove_all(one.directory);
  std::filesystem::remove_all(fleet.directory);
}

}  // namespace
}  // namespace riderless::bus
