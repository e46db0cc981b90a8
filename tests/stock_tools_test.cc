// Stock DDS tools see the services (issue 15): an independent Cyclone DDS participant that
// uses only the generated types and the shipped deploy/dds/cyclonedds.xml receives State
// samples; our own tools told `--network vendor` with either vendor's shipped file do too.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "run_helpers.h"
#include "running_services.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

std::string CycloneUri() { return "file://" + SourceDir() + "/deploy/dds/cyclonedds.xml"; }
std::string FastProfile() { return SourceDir() + "/deploy/dds/fastdds-profile.xml"; }

TEST(StockTools, IndependentCycloneSubscriberWithTheShippedFileReceivesStates) {
  // Services on their default network, one on each vendor: the stock participant must find
  // a Fast DDS plant too.
  for (const char* mw : {"fastdds", "cyclonedds"}) {
    const int domain = kDomainStockCyclone + (std::string(mw) == "fastdds" ? 0 : 6);
    RunningServices s(domain, mw, mw);
    Process sub({TestBinDir() + "/stock_cyclone_subscriber", std::to_string(domain), "5", "30"},
                {{"CYCLONEDDS_URI", CycloneUri()}});
    ASSERT_EQ(sub.Wait(40s), 0) << mw << ": " << sub.Describe();
    const auto lines = sub.StdoutLines();
    ASSERT_EQ(lines.size(), 5u);
    for (const auto& l : lines) {
      const auto j = nlohmann::json::parse(l);
      EXPECT_EQ(j["bicycle_id"], 1);
      EXPECT_EQ(j["model_name"], "paper");
      EXPECT_GT(j["speed"].get<double>(), 0.9);
    }
  }
}

TEST(StockTools, NetworkVendorWithTheShippedFilesMatchesTheDefaults) {
  const int domain = kDomainStockCyclone + 1;
  RunningServices s(domain, "cyclonedds", "cyclonedds");
  for (const char* mw : {"cyclonedds", "fastdds"}) {
    Process echo({BinDir() + "/riderless", "echo", "riderless/state", "--count", "3", "--json",
                  "--timeout", "30", "--network", "vendor", "--middleware", mw, "--domain",
                  std::to_string(domain)},
                 {{"CYCLONEDDS_URI", CycloneUri()}, {"FASTRTPS_DEFAULT_PROFILES_FILE", FastProfile()}});
    ASSERT_EQ(echo.Wait(40s), 0) << mw << ": " << echo.Describe();
    EXPECT_EQ(echo.StdoutLines().size(), 3u) << mw;
  }
}

// `--network configured` (the default) builds Cyclone's configuration itself. A
// RIDERLESS_CYCLONEDDS_URI still reaches it, after the bus's: here a trace, the way one finds
// out why a participant or a secure match fails. CYCLONEDDS_URI, which a shell may export for
// other Cyclone programs, does not: multicast stays off.
TEST(StockTools, TheUsersCycloneddsUriReachesAConfiguredProcess) {
  const int domain = kDomainCycloneUri;
  RunningServices s(domain, "cyclonedds", "cyclonedds");
  struct Scratch {
    std::string dir = TempFile("cyclone-trace", "");
    Scratch() { std::filesystem::create_directories(dir); }
    ~Scratch() { std::filesystem::remove_all(dir); }
  } scratch;
  // As docs/bus.md shows it: Cyclone expands ${CYCLONEDDS_PID} itself.
  Process echo({BinDir() + "/riderless", "echo", "riderless/state", "--count", "3", "--json",
                "--timeout", "30", "--middleware", "cyclonedds", "--domain", std::to_string(domain)},
               {{"RIDERLESS_CYCLONEDDS_URI",
                 "<Tracing><Verbosity>finest</Verbosity><OutputFile>" + scratch.dir +
                     "/cdds-${CYCLONEDDS_PID}.log</OutputFile></Tracing>"},
                {"CYCLONEDDS_URI", "<General><AllowMulticast>true</AllowMulticast></General>"}});
  ASSERT_EQ(echo.Wait(40s), 0) << echo.Describe();
  EXPECT_EQ(echo.StdoutLines().size(), 3u);
  const std::string trace = scratch.dir + "/cdds-" + std::to_string(echo.pid()) + ".log";
  std::ifstream in(trace);
  ASSERT_TRUE(in) << "no trace at " << trace;
  bool multicast_off = false, matched = false;
  for (std::string line; std::getline(in, line);) {
    if (line.find("General/AllowMulticast") != std::string::npos) {
      multicast_off = line.find("false") != std::string::npos;
    }
    // finest: the match of our reader with the plant's State writer is in it.
    matched = matched || line.find("reader_add_connection") != std::string::npos;
  }
  EXPECT_TRUE(multicast_off) << "the exported CYCLONEDDS_URI changed the configured network";
  EXPECT_TRUE(matched) << "no reader_add_connection in " << trace;
}

// A RIDERLESS_CYCLONEDDS_URI Cyclone cannot read is refused at start, by name, with Cyclone's
// own reason; nothing runs on a configuration half taken.
TEST(StockTools, AnUnreadableCycloneddsUriIsRefusedByName) {
  for (const char* bad : {"<Tracing><Verbosity>bogus</Verbosity>", "file:///nonexistent/cdds.xml",
                          "<NoSuchSetting>1</NoSuchSetting>"}) {
    SCOPED_TRACE(bad);
    Process echo({BinDir() + "/riderless", "echo", "riderless/state", "--count", "1", "--timeout",
                  "2", "--middleware", "cyclonedds", "--domain", std::to_string(kDomainCycloneUri)},
                 {{"RIDERLESS_CYCLONEDDS_URI", bad}});
    const int rc = echo.Wait(20s);
    EXPECT_NE(rc, 0) << echo.Describe();
    EXPECT_NE(echo.Stderr().find("with RIDERLESS_CYCLONEDDS_URI"), std::string::npos)
        << echo.Describe();
  }
}

}  // namespace
}  // namespace riderless::testing
