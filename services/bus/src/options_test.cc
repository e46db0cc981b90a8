#include "riderless/bus/options.h"

#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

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
// default stays the DDS default partition; with --security the per-bicycle mode is refused
// (its permissions name no partitions yet), not left to fail inside a vendor.
TEST(BusOptions, PartitionsFromTheCommandLineOrTheEnvironmentAndNotWithSecurity) {
  ::unsetenv("RIDERLESS_PARTITIONS");
  ::unsetenv("RIDERLESS_SECURITY");
  EXPECT_EQ(Parsed({}).partitions, Partitions::kDefault);
  EXPECT_EQ(Parsed({"--partitions", "bicycle"}).partitions, Partitions::kPerBicycle);
  ::setenv("RIDERLESS_PARTITIONS", "bicycle", 1);
  EXPECT_EQ(Parsed({}).partitions, Partitions::kPerBicycle);
  ::unsetenv("RIDERLESS_PARTITIONS");
  EXPECT_THROW(Parsed({"--partitions", "fleet"}), CLI::ValidationError);
  EXPECT_THROW(Parsed({"--partitions", "bicycle", "--security", "/nonexistent"}), CLI::ValidationError);
  BusOptions o;
  o.partitions = Partitions::kPerBicycle;
  o.security.directory = "/nonexistent";
  try {
    Validate(o);
    ADD_FAILURE() << "per-bicycle partitions accepted with --security";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--partitions default"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace riderless::bus
