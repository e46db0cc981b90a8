// The measurement analysis and the report, on synthetic runs and on captured tool output.

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "riderless/bench/baselines.h"
#include "riderless/bench/distribution.h"
#include "riderless/bench/measurement.h"
#include "riderless/bench/report.h"

namespace riderless::bench {
namespace {

TEST(BenchDistribution, NearestRankPercentiles) {
  Distribution d;
  for (int i = 1; i <= 1000; ++i) d.Add(i);
  EXPECT_EQ(d.Percentile(0.5), 500);
  EXPECT_EQ(d.Percentile(0.99), 990);
  EXPECT_EQ(d.Percentile(0.999), 999);
  EXPECT_EQ(d.Max(), 1000);
  EXPECT_EQ(d.Min(), 1);
  EXPECT_DOUBLE_EQ(d.Mean(), 500.5);
  const auto j = d.ToJson();
  for (const char* k : {"p50", "p90", "p99", "p99_9", "max"}) EXPECT_TRUE(j[k].is_number()) << k;
  EXPECT_TRUE(Distribution{}.ToJson()["p50"].is_null());
}

TEST(BenchDistribution, HistogramCountsEverySample) {
  Distribution d;
  for (int i = 0; i < 100; ++i) d.Add(100 + i);
  d.Add(5000);
  const Histogram h = d.MakeHistogram();
  std::uint64_t n = 0;
  for (auto c : h.counts) n += c;
  EXPECT_EQ(n, 101u);
  EXPECT_EQ(h.edges_us.size(), h.counts.size() + 1);
  EXPECT_LE(h.edges_us.front(), 100);
  EXPECT_GT(h.edges_us.back(), 5000);
}

Measurement Synthetic() {
  Measurement m;
  m.pairing = "cyclonedds:fastdds";
  m.ping_middleware = "cyclonedds";
  m.pong_middleware = "fastdds";
  m.period_ns = 1'000'000;
  m.budget_ns = 1'000'000;
  for (int k = 0; k < 100; ++k) {
    Cycle c;
    c.scheduled_ns = 1'000'000'000 + k * m.period_ns;
    c.woke_ns = c.scheduled_ns + 50'000;
    c.sent_ns = c.woke_ns + 1'000;
    c.answered_ns = c.sent_ns + 100'000;
    if (k == 10) c.answered_ns = c.sent_ns + 1'500'000;  // late
    if (k == 20) c.answered_ns = -1;                      // lost
    if (k == 30) c.skipped = true;                        // overrun
    m.cycles.push_back(c);
  }
  return m;
}

TEST(BenchFigures, LatencyJitterAndMisses) {
  const Figures f = Figures::Of(Synthetic());
  EXPECT_EQ(f.cycles, 100u);
  EXPECT_EQ(f.late, 1u);
  EXPECT_EQ(f.lost, 1u);
  EXPECT_EQ(f.skipped, 1u);
  EXPECT_EQ(f.deadline_misses, 3u);
  EXPECT_EQ(f.latency_us.count(), 98u);
  EXPECT_EQ(f.jitter_us.count(), 99u);
  EXPECT_DOUBLE_EQ(f.latency_us.Percentile(0.5), 100);
  EXPECT_DOUBLE_EQ(f.latency_us.Max(), 1500);
  EXPECT_DOUBLE_EQ(f.jitter_us.Percentile(0.99), 50);
  EXPECT_DOUBLE_EQ(f.interval_error_us.Max(), 0);
}

TEST(BenchFigures, MissesAreThePeriodsTheyBeganAndPoolWithTheWitness) {
  Measurement m = Synthetic();
  const auto starts = MissedPeriodStarts(m);
  ASSERT_EQ(starts.size(), 3u);  // late, lost, skipped
  EXPECT_EQ(starts[0], m.cycles[10].scheduled_ns);
  EXPECT_EQ(starts[2], m.cycles[30].scheduled_ns);
  // No witness: no attribution in the figures.
  EXPECT_FALSE(Figures::Of(m).ToJson(false).contains("misses_in_machine_stall"));
  m.misses_in_machine_stall = 2;
  const auto j = Figures::Of(m).ToJson(false);
  EXPECT_EQ(j["misses_in_machine_stall"], 2);
  EXPECT_EQ(j["misses_machine_running"], 1);
  Figures pooled;
  pooled.Append(Figures::Of(m));
  pooled.Append(Figures::Of(m));
  EXPECT_EQ(pooled.misses_in_machine_stall, 4);
  Measurement unwatched = Synthetic();
  pooled.Append(Figures::Of(unwatched));  // one run without a witness: no pooled figure
  EXPECT_EQ(pooled.misses_in_machine_stall, -1);
}

constexpr const char* kDdsperfOutput = R"([11241] participant vm:11241: new (self)
[11241] 1.000  vm:11231 size 12 mean 24.979us min 12.208us 50% 18.000us 90% 34.540us 99% 50.000us max 494.905us cnt 1000
[11241] 1.000  rss:7.2MB vcsw:2041 ivcsw:433 ddsperf:1%+1% recvUC:1%+0%
[11241] 2.000  vm:11231 size 12 mean 24.958us min 12.198us 50% 20.000us 90% 34.380us 99% 60.000us max 1.200ms cnt 1000
)";

TEST(BenchBaselines, DdsperfFiguresAreDoubledToTheRealRoundTrip) {
  const auto f = ParseDdsperfOutput(kDdsperfOutput);
  ASSERT_TRUE(f.has_value());
  // Two seconds of 1000: the run's median lies between the two seconds' medians, its 99 %
  // between their 99 %s; all doubled.
  EXPECT_GT(f->p50, 2 * 18.0);
  EXPECT_LT(f->p50, 2 * 20.0);
  EXPECT_GT(f->p99, 2 * 50.0);
  EXPECT_LT(f->p99, 2 * 60.0);
  EXPECT_DOUBLE_EQ(f->max, 2 * 1200.0);
  EXPECT_EQ(f->samples, 2000u);
  EXPECT_FALSE(ParseDdsperfOutput("[1] participant gone\n").has_value());
}

// riderless-bench --rounds: a floor measured in rounds is read as one run of all of them.
TEST(BenchBaselines, RoundsPoolIntoOneFloor) {
  BaselineResult a, b, failed;
  a.samples_us = {100, 110, 120};
  a.figures = BaselineFigures{110, 120, 120, 120, 3};
  b.samples_us = {200, 210};
  b.figures = BaselineFigures{200, 210, 210, 210, 2};
  failed.error = "raw ping exited 1";
  const BaselineResult raw = PoolRounds({a, failed, b});
  ASSERT_TRUE(raw.figures.has_value()) << raw.error;
  EXPECT_EQ(raw.figures->samples, 5u);
  EXPECT_DOUBLE_EQ(raw.figures->p50, 120);  // nearest rank 3 of 100 110 120 200 210
  EXPECT_DOUBLE_EQ(raw.figures->max, 210);
  EXPECT_NE(raw.note.find("1 of 3 rounds gave no figures"), std::string::npos) << raw.note;
  // ddsperf's rounds: their per-second reports together, as if printed by one run.
  BaselineResult d1, d2;
  d1.printed = kDdsperfOutput;
  d1.figures = ParseDdsperfOutput(d1.printed);
  d2.printed = kDdsperfOutput;
  d2.figures = d1.figures;
  const BaselineResult dds = PoolRounds({d1, d2});
  ASSERT_TRUE(dds.figures.has_value());
  EXPECT_EQ(dds.figures->samples, 4000u);
  EXPECT_DOUBLE_EQ(dds.figures->p50, d1.figures->p50);
  // No round with figures: no figures, and the first round's reason.
  const BaselineResult none = PoolRounds({failed, failed});
  EXPECT_FALSE(none.figures.has_value());
  EXPECT_EQ(none.error, "raw ping exited 1");
}

TEST(BenchBaselines, DdsperfAtAControlRateIsNotTheMeanOfPerSecondMaxima) {
  // Ten seconds of 100 samples at 100 Hz; one second has a 5 ms spike, which is also its
  // "99%". The run's p99 (about the 10th largest of 1000) is ~35 us one way, whereas the
  // mean of the per-second 99 %s would be ~530 us.
  std::string text;
  for (int i = 0; i < 10; ++i) {
    text += "[1] 1.000  h:2 size 12 mean 30us min 20.000us 50% 25.000us 90% 30.000us 99% " +
            std::string(i == 0 ? "5000.000us" : "35.000us") + " max " +
            std::string(i == 0 ? "5000.000us" : "35.000us") + " cnt 100\n";
  }
  const auto f = ParseDdsperfOutput(text);
  ASSERT_TRUE(f.has_value());
  EXPECT_LT(f->p99, 2 * 100.0);    // the one spiky second does not make the run's p99
  EXPECT_DOUBLE_EQ(f->max, 2 * 5000.0);
}

TEST(BenchBaselines, CyclictestHistogramWithOverflow) {
  const std::string json = R"({"thread": {"0": {"histogram": {"80": 90, "85": 8, "300": 1},
                               "cycles": 100, "min": 80, "max": 3676, "avg": 109.9}}})";
  const auto f = ParseCyclictestJson(json);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->p50, 80);
  EXPECT_EQ(f->p99, 300);
  EXPECT_EQ(f->max, 3676);
  // One cycle beyond the histogram's range: the 100th percentile is bounded by the max.
  EXPECT_FALSE(ParseCyclictestJson("not json").has_value());
}

TEST(BenchReport, EveryFigureOfTheContract) {
  Baselines b;
  b.ran = true;
  b.ddsperf.figures = BaselineFigures{40, 60, 100, 900, 2000};
  b.cyclictest.error = "cyclictest not found on PATH (Debian package rt-tests)";
  const auto r = MakeReport({Synthetic()}, b, {{"host", "test"}});
  EXPECT_EQ(r["cycles"], 100);
  EXPECT_EQ(r["deadline_misses"], 3);
  for (const char* d : {"latency_us", "jitter_us"}) {
    for (const char* k : {"p50", "p90", "p99", "p99_9", "max"}) {
      EXPECT_TRUE(r[d][k].is_number()) << d << "." << k;
    }
  }
  EXPECT_EQ(r["baseline"]["ddsperf_rtt_us"]["p50"], 40.0);
  EXPECT_EQ(r["baseline"]["ddsperf_rtt_us"]["p99"], 100.0);
  EXPECT_TRUE(r["baseline"]["cyclictest_us"].is_null());
  EXPECT_NE(r["baseline"]["cyclictest"]["reason"].get<std::string>().find("rt-tests"), std::string::npos);
  EXPECT_DOUBLE_EQ(r["ratios"]["latency_p99_to_ddsperf_rtt_p99"].get<double>(), 15.0);
  EXPECT_TRUE(r["ratios"]["jitter_p99_to_cyclictest_p99"].is_null());
  ASSERT_EQ(r["runs"].size(), 1u);
  EXPECT_TRUE(r["runs"][0].contains("histograms"));
}

// Each run is judged against the raw-API floor of its own pairing; pooled runs meet a raw
// target when every ping-pong run does, and the whole-loop runs (not a ping-pong) do not count.
TEST(BenchReport, RawFloorTargetsPerPairingAndPooled) {
  Measurement even = Synthetic();  // cyclonedds:fastdds
  Measurement twice = Synthetic();
  twice.pairing = "fastdds:fastdds";
  const double p50 = MakeReport({even}, Baselines{}, {})["latency_us"]["p50"].get<double>();
  Baselines b;
  b.ran = true;
  b.raw["cyclonedds:fastdds"].figures = BaselineFigures{p50, p50, 1e6, 1e6, 100};
  b.raw["fastdds:fastdds"].figures = BaselineFigures{p50 / 2, p50 / 2, 1e6, 1e6, 100};

  const auto one = MakeReport({even}, b, {});
  EXPECT_DOUBLE_EQ(one["ratios"]["latency_p50_to_raw_rtt_p50"].get<double>(), 1.0);
  EXPECT_EQ(one["meets_targets"]["latency_p50_within_1_1x_raw"], true);

  const auto both = MakeReport({even, twice}, b, {});
  EXPECT_DOUBLE_EQ(both["runs"][1]["ratios"]["latency_p50_to_raw_rtt_p50"].get<double>(), 2.0);
  EXPECT_EQ(both["runs"][1]["meets_targets"]["latency_p50_within_1_1x_raw"], false);
  EXPECT_EQ(both["meets_targets"]["latency_p50_within_1_1x_raw"], false);
  EXPECT_EQ(both["meets_targets"]["latency_p99_within_1_5x_raw"], true);

  twice.kind = "loop-lockstep";
  EXPECT_EQ(MakeReport({even, twice}, b, {})["meets_targets"]["latency_p50_within_1_1x_raw"], true);
  EXPECT_TRUE(MakeReport({even, twice}, Baselines{}, {})["meets_targets"]
                  ["latency_p50_within_1_1x_raw"].is_null());
}

TEST(BenchReport, CsvHasOneLinePerCycle) {
  const std::string path = ::testing::TempDir() + "/bench.csv";
  WriteCsv(path, {Synthetic()});
  std::ifstream in(path);
  std::string line;
  int n = 0;
  std::getline(in, line);
  EXPECT_EQ(line, "pairing,cycle,scheduled_ms,jitter_us,latency_us,miss,skipped");
  std::string lost;
  while (std::getline(in, line)) {
    ++n;
    if (n == 21) lost = line;
  }
  EXPECT_EQ(n, 100);
  EXPECT_EQ(lost, "cyclonedds:fastdds,20,20.000000,50.000,,1,0");
}

}  // namespace
}  // namespace riderless::bench
