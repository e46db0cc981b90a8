// Every topic crosses between every pairing of vendors, field by field, through real
// processes on loopback (reference_samples.h gives every field of every message type a
// value of its own, from the field lists generated from the IDL): Fast→Fast, Cyclone→Cyclone, Fast→Cyclone, Cyclone→Fast.

#include <chrono>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pairings.h"
#include "riderless/bus/messages.h"
#include "process.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

class CrossVendor : public ::testing::TestWithParam<Pairing> {};

std::string Probe() { return TestBinDir() + "/bus_probe"; }

TEST_P(CrossVendor, EveryTopicArrivesFieldByField) {
  const Pairing p = GetParam();
  const std::string domain = std::to_string(kDomainCrossVendorTopics + p.index);
  Process receiver({Probe(), "receive", "--middleware", p.second, "--domain", domain,
                    "--count", "6", "--seconds", "20"});
  Process sender({Probe(), "send", "--middleware", p.first, "--domain", domain, "--count",
                  "6", "--seconds", "25"});
  const int rc = receiver.Wait(std::chrono::seconds(30));
  ASSERT_EQ(rc, 0) << receiver.Describe() << "\nsender:\n" << sender.Describe();
  const auto lines = receiver.StdoutLines();
  // One line per message type of the IDL: every field of each, from its one description.
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(bus::kMessageTypeCount)) << receiver.Describe();
  for (const auto& line : lines) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["received"], 6) << line;
    EXPECT_EQ(j["mismatched"], 0) << line;
    EXPECT_TRUE(j["mismatched_fields"].empty()) << line;
  }
}

TEST_P(CrossVendor, StateAndCommandRoundTrip) {
  const Pairing p = GetParam();
  const std::string domain = std::to_string(kDomainCrossVendorRoundTrip + p.index);
  Process pong({Probe(), "pong", "--middleware", p.second, "--domain", domain, "--seconds",
                "30"});
  Process ping({Probe(), "ping", "--middleware", p.first, "--domain", domain, "--count",
                "500", "--period-ms", "2", "--seconds", "25"});
  ASSERT_EQ(ping.Wait(std::chrono::seconds(30)), 0) << ping.Describe() << pong.Describe();
  const auto j = nlohmann::json::parse(ping.StdoutLines().at(0));
  // Discovery with unicast loopback peers takes well under the ~8 s that loopback without
  // peers takes between the two vendors.
  EXPECT_LT(j["discovery_s"].get<double>(), 3.0) << j.dump();
  EXPECT_GE(j["samples"].get<int>(), 495) << j.dump();
  RecordProperty("discovery_s", std::to_string(j["discovery_s"].get<double>()));
  RecordProperty("rtt_p50_us", std::to_string(j["rtt_us"]["p50"].get<double>()));
  std::cout << p.first << " -> " << p.second << ": " << j.dump() << "\n";
}

INSTANTIATE_TEST_SUITE_P(Pairings, CrossVendor, AllPairings(), [](const auto& info) {
  return PairingName(info.param, "", "to_");
});

TEST(BusProbeBadInput, UnknownMiddlewareIsAOneLineUsageError) {
  Process p({Probe(), "send", "--middleware", "opendds"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  const std::string err = p.Stderr();
  EXPECT_NE(err.find("--middleware"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(BusProbeBadInput, DomainOutOfRangeIsAUsageError) {
  Process p({Probe(), "send", "--domain", "500"});
  EXPECT_EQ(p.Wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(p.Stderr().find("--domain"), std::string::npos) << p.Stderr();
}

}  // namespace
}  // namespace riderless::testing
