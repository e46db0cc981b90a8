// riderless-bench as a real process: a few thousand cycles produce a well-formed report with
// every figure, the CSV and the picture; bad input is a one-line usage error. (How fast the
// figures are is for measurement runs to say, never asserted here.)

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

std::string Bench() { return BinDir() + "/riderless-bench"; }

void ExpectFigures(const nlohmann::json& d, const std::string& where) {
  for (const char* k : {"p50", "p90", "p99", "p99_9", "max"}) {
    EXPECT_TRUE(d.contains(k) && d[k].is_number()) << where << "." << k << " in " << d.dump();
  }
}

int Lines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

// The cycles the CSV marks as missed (its "miss" column).
std::int64_t CsvMisses(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // pairing,cycle,scheduled_ms,jitter_us,latency_us,miss,skipped
  std::int64_t n = 0;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string field;
    for (int i = 0; i < 6 && std::getline(row, field, ','); ++i) {
    }
    if (field == "1") ++n;
  }
  return n;
}

TEST(BenchProcess, TwoThousandCyclesGiveEveryFigureWithBaselines) {
  const std::string dir = ::testing::TempDir();
  const std::string csv = dir + "/bench-run.csv", plot = dir + "/bench-run.png",
                    out = dir + "/bench-run.json";
  Process p({Bench(), "--domain", std::to_string(kDomainBenchRun), "--cycles", "2000",
             "--period-ms", "1", "--baseline-seconds", "3", "--json", "--csv", csv, "--plot",
             plot, "--out", out});
  ASSERT_EQ(p.Wait(90s), 0) << p.Describe();
  const auto lines = p.StdoutLines();
  ASSERT_EQ(lines.size(), 1u) << p.Describe();
  const auto j = nlohmann::json::parse(lines[0]);
  EXPECT_EQ(j["cycles"], 2000);
  ASSERT_TRUE(j["deadline_misses"].is_number_unsigned()) << j.dump();
  // The report's misses are the cycles the CSV of the same run marks as missed (two outputs
  // of one measurement, written by different code), and the stall witness ran: the misses
  // it puts in a machine stall are some of those.
  const auto misses = j["deadline_misses"].get<std::int64_t>();
  EXPECT_EQ(CsvMisses(csv), misses) << j.dump();
  ASSERT_TRUE(j["misses_in_machine_stall"].is_number_integer()) << j.dump();
  const auto in_stall = j["misses_in_machine_stall"].get<std::int64_t>();
  EXPECT_GE(in_stall, 0);
  EXPECT_LE(in_stall, misses);
  EXPECT_TRUE(j["setup"]["stall_witness"].is_string()) << j["setup"].dump();
  ExpectFigures(j["latency_us"], "latency_us");
  ExpectFigures(j["jitter_us"], "jitter_us");
  ASSERT_TRUE(j.contains("baseline"));
  const auto& b = j["baseline"];
  // Each baseline ran and gave its figures: ddsperf (cyclonedds-tools) and cyclictest
  // (rt-tests) are installed by deploy/install-deps.sh, so a missing one is a broken machine,
  // not a pass.
  for (const auto& [key, detail, fields] :
       {std::tuple{"ddsperf_rtt_us", "ddsperf", std::vector<std::string>{"p50", "p99"}},
        std::tuple{"cyclictest_us", "cyclictest", std::vector<std::string>{"p99", "max"}}}) {
    ASSERT_TRUE(b.contains(key)) << b.dump();
    ASSERT_FALSE(b[key].is_null()) << detail << " gave no figures: " << b[detail].dump();
    for (const auto& f : fields) EXPECT_GT(b[key][f].get<double>(), 0) << key << "." << f;
  }
  for (const char* r : {"latency_p99_to_ddsperf_rtt_p99", "jitter_p99_to_cyclictest_p99"}) {
    EXPECT_TRUE(j["ratios"].contains(r)) << j["ratios"].dump();
  }
  // The raw-API floor of the pairing (bench/raw/, built beside riderless-bench) ran in the
  // same run, and the run's latency is a ratio to it.
  ASSERT_TRUE(b["raw_rtt_us"].contains("cyclonedds:cyclonedds")) << b.dump();
  ASSERT_TRUE(b["raw_rtt_us"]["cyclonedds:cyclonedds"].is_object()) << b["raw"].dump();
  EXPECT_GT(b["raw_rtt_us"]["cyclonedds:cyclonedds"]["p50"].get<double>(), 0.0);
  EXPECT_TRUE(j["runs"][0]["ratios"]["latency_p50_to_raw_rtt_p50"].is_number()) << j["runs"][0]["ratios"].dump();
  EXPECT_TRUE(j["runs"][0]["meets_targets"]["latency_p50_within_1_1x_raw"].is_boolean());
  ASSERT_EQ(j["runs"].size(), 1u);
  EXPECT_EQ(j["runs"][0]["pairing"], "cyclonedds:cyclonedds");
  EXPECT_TRUE(j["runs"][0]["histograms"]["latency_us"]["counts"].is_array());
  EXPECT_EQ(Lines(csv), 2001);  // header + one per cycle
  struct stat st {};
  EXPECT_EQ(::stat(plot.c_str(), &st), 0) << j["outputs"].dump();
  EXPECT_GT(st.st_size, 1000);
  std::ifstream f(out);
  EXPECT_EQ(nlohmann::json::parse(f)["cycles"], 2000);
  // The progress line went to stderr.
  EXPECT_NE(p.Stderr().find("2000/2000 cycles"), std::string::npos) << p.Stderr();
}

TEST(BenchProcess, CrossVendorPairing) {
  Process p({Bench(), "--domain", std::to_string(kDomainBenchRun + 1), "--cycles", "2000",
             "--period-ms", "1", "--pairing", "fastdds:cyclonedds", "--no-baselines", "--json",
             "--quiet"});
  ASSERT_EQ(p.Wait(30s), 0) << p.Describe();
  const auto j = nlohmann::json::parse(p.StdoutLines().at(0));
  EXPECT_EQ(j["pairing"], "fastdds:cyclonedds");
  EXPECT_EQ(j["runs"][0]["ping_middleware"], "fastdds");
  EXPECT_EQ(j["runs"][0]["pong_middleware"], "cyclonedds");
  ExpectFigures(j["latency_us"], "latency_us");
  EXPECT_TRUE(j["baseline"]["ddsperf_rtt_us"].is_null());
  EXPECT_EQ(j["baseline"]["ddsperf"]["reason"], "not run (--no-baselines)");
}

// --loop: the real plant and controller, lockstep and real time, in the same report as the
// ping-pong, each period's latency split into its legs — which add up to it.
TEST(BenchProcess, LoopRunsTheRealServicesWithTheirLegs) {
  Process p({Bench(), "--domain", std::to_string(kDomainBenchLoop), "--loop", "--pairing",
             "cyclonedds:fastdds", "--cycles", "300", "--warmup", "20", "--period-ms", "10",
             "--no-baselines", "--json", "--quiet"});
  ASSERT_EQ(p.Wait(90s), 0) << p.Describe();
  const auto j = nlohmann::json::parse(p.StdoutLines().at(0));
  ASSERT_EQ(j["runs"].size(), 3u) << j.dump();
  EXPECT_EQ(j["runs"][0]["kind"], "ping-pong");
  EXPECT_EQ(j["runs"][1]["kind"], "loop-lockstep");
  EXPECT_EQ(j["runs"][2]["kind"], "loop-realtime");
  for (int i : {1, 2}) {
    const auto& r = j["runs"][i];
    EXPECT_EQ(r["pairing"], "cyclonedds:fastdds");
    EXPECT_GE(r["cycles"].get<int>(), 300) << r.dump();
    ExpectFigures(r["latency_us"], "latency_us");
    ASSERT_TRUE(r.contains("legs_us")) << r.dump();
    double legs = 0;
    for (const char* leg : {"to_controller", "compute", "to_plant"}) {
      ExpectFigures(r["legs_us"][leg], leg);
      EXPECT_EQ(r["legs_us"][leg]["count"], r["latency_us"]["count"]) << leg;
      legs += r["legs_us"][leg]["mean"].get<double>();
    }
    EXPECT_NEAR(legs, r["latency_us"]["mean"].get<double>(), 1.0) << r["legs_us"].dump();
    EXPECT_TRUE(r["plant_period_jitter_us"].is_object() || i == 1) << r.dump();
    EXPECT_FALSE(r["plant_fallen"].get<bool>());
  }
}

// --rounds: the pairing and its floors take turns, and the report pools the rounds: every
// cycle counted once, each round's own p50 ratio listed, the floors pooled over the rounds
// (ddsperf beside the Cyclone pairing, not after it), and no wake-to-wake interval taken
// across the pause between two rounds.
TEST(BenchProcess, RoundsPoolThePingPongAndItsFloors) {
  const std::string svg = ::testing::TempDir() + "/bench-rounds.svg";
  Process p({Bench(), "--domain", std::to_string(kDomainBenchRounds), "--pairing",
             "cyclonedds:cyclonedds", "--rounds", "3", "--cycles", "900", "--warmup", "50",
             "--period-ms", "2", "--baseline-seconds", "3", "--json", "--quiet", "--plot", svg});
  ASSERT_EQ(p.Wait(120s), 0) << p.Describe();
  const auto j = nlohmann::json::parse(p.StdoutLines().at(0));
  ASSERT_EQ(j["runs"].size(), 1u) << j.dump();
  const auto& run = j["runs"][0];
  EXPECT_EQ(run["cycles"], 900);
  ASSERT_TRUE(run["rounds"].is_array()) << run.dump();
  ASSERT_EQ(run["rounds"].size(), 3u) << run["rounds"].dump();
  double lo = 1e9, hi = 0;
  for (const auto& r : run["rounds"]) {
    ASSERT_TRUE(r["latency_p50_to_raw_rtt_p50"].is_number()) << r.dump();
    EXPECT_NEAR(r["latency_p50_to_raw_rtt_p50"].get<double>(),
                r["latency_p50_us"].get<double>() / r["raw_rtt_p50_us"].get<double>(), 1e-9);
    lo = std::min(lo, r["raw_rtt_p50_us"].get<double>());
    hi = std::max(hi, r["raw_rtt_p50_us"].get<double>());
  }
  // The pooled floor is every round's samples together: 1 s at 2 ms per round, minus the
  // raw ping's warm-up, and its median lies between the rounds' medians.
  const auto& raw = j["baseline"]["raw_rtt_us"]["cyclonedds:cyclonedds"];
  ASSERT_TRUE(raw.is_object()) << j["baseline"].dump();
  EXPECT_GE(raw["samples"].get<int>(), 3 * 400) << raw.dump();
  EXPECT_LE(raw["samples"].get<int>(), 3 * 500) << raw.dump();
  EXPECT_GE(raw["p50"].get<double>(), lo);
  EXPECT_LE(raw["p50"].get<double>(), hi);
  // The floor's note counts a round's cycles: answered and not, out of all it ran.
  const std::string raw_note = j["baseline"]["raw"]["cyclonedds:cyclonedds"]["note"].get<std::string>();
  std::smatch counted;
  ASSERT_TRUE(std::regex_search(raw_note, counted, std::regex("([0-9]+) of ([0-9]+) cycles unanswered")))
      << raw_note;
  EXPECT_GE(std::stoi(counted[2]), 400) << raw_note;
  EXPECT_LE(std::stoi(counted[1]), std::stoi(counted[2])) << raw_note;
  EXPECT_NE(j["baseline"]["ddsperf"]["note"].get<std::string>().find("3 rounds pooled"),
            std::string::npos) << j["baseline"]["ddsperf"].dump();
  ASSERT_TRUE(j["baseline"]["ddsperf_rtt_us"].is_object()) << j["baseline"].dump();
  EXPECT_TRUE(run["ratios"]["latency_p50_to_raw_rtt_p50"].is_number());
  const auto skipped = run["skipped"].get<int>();
  EXPECT_LE(run["interval_error_us"]["count"].get<int>(), 900 - 3 - skipped) << run.dump();
  // The picture marks where rounds 2 and 3 began and the pairing's raw floor.
  std::ifstream in(svg);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* label : {"round 2", "round 3", "raw-API RTT p50"}) {
    EXPECT_NE(text.find(label), std::string::npos) << label << " not in " << svg;
  }
}

TEST(BenchProcess, BadPairingIsAOneLineUsageError) {
  Process p({Bench(), "--pairing", "fastdds:opendds", "--domain", std::to_string(kDomainBenchRun + 2)});
  EXPECT_EQ(p.Wait(10s), 2) << p.Describe();
  const std::string err = p.Stderr();
  EXPECT_NE(err.find("opendds"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

}  // namespace
}  // namespace riderless::testing
