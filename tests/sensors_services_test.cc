// Issue 29 through the real services: riderless-plant --sensors (the simulated parts and
// the host's estimator) in lockstep with the real controller on the shipped schedule, and
// the same estimator behind the hardware gateway with a version-1 board (no accelerometer).
// The hour itself runs in-process (plant/src/sensor_closed_loop_test.cc: the same classes,
// 0.3 s of wall time per simulated hour); here two minutes, which take a few seconds.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

std::string Schedule() { return SourceDir() + "/gains/schedules/paper-prototype.json"; }

struct LockstepRun {
  nlohmann::json summary;
  std::vector<RecordRow> rows;
  double wall_s = 0;
};

LockstepRun Lockstep(const std::string& scenario, int domain, const std::vector<std::string>& plant_args,
             double duration, const std::vector<std::string>& run_args = {}) {
  const std::string record = TempFile("sensors", ".csv");
  std::vector<std::string> argv = {BinDir() + "/riderless", "run", "--scenario", scenario,
                                   "--mode", "lockstep", "--domain", std::to_string(domain),
                                   "--gains", Schedule(), "--record", record, "--json",
                                   "--duration", std::to_string(duration)};
  for (const auto& a : plant_args) argv.push_back("--plant-arg=" + a);
  argv.insert(argv.end(), run_args.begin(), run_args.end());
  const auto start = std::chrono::steady_clock::now();
  Process run(argv);
  const int rc = run.Wait(120s);
  LockstepRun r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto lines = run.StdoutLines();
  EXPECT_FALSE(lines.empty()) << run.Describe();
  if (lines.empty()) return r;
  r.summary = nlohmann::json::parse(lines.back());
  EXPECT_TRUE(rc == 0 || rc == 1) << run.Describe();
  r.rows = ReadRecord(record);
  std::filesystem::remove(record);
  return r;
}

double MaxAbsRollAfter(const std::vector<RecordRow>& rows, double t0) {
  double m = 0;
  for (const auto& row : rows) {
    if (row.t >= t0) m = std::max(m, std::abs(row.phi));
  }
  return m;
}

std::string ConstantSpeedScenario(double v, double duration) {
  const std::string file = TempFile("constant", ".json");
  std::ofstream f(file);
  f << R"({"name": "constant", "model": "paper", "duration_s": )" << duration
    << R"(, "initial_state": {"phi_deg": 1.0}, "speed": {"type": "constant", "v": )" << v << "}}";
  return file;
}

// Issue 29's first finding, fixed: the paper's controlled run extended to two minutes on
// the sensor chain (it fell at 30.3 s on the prototype's chain), speed holding at 1.0 m/s
// after 10.5 s. Recorded with the estimate (riderless run --record-estimate): the state the
// controller was given beside the true one, as `riderless report` draws it.
TEST(SensorsThroughTheServices, PaperControlledRunOnTheSensorChainStaysWithinADegree) {
  const LockstepRun r = Lockstep("paper-controlled", kDomainSensorsPaper, {"--sensors"}, 120.0, {"--record-estimate"});
  ASSERT_TRUE(r.summary["plant"].is_object()) << r.summary.dump(2);
  const auto& plant = r.summary["plant"];
  EXPECT_FALSE(plant["fallen"].get<bool>()) << plant.dump(2);
  EXPECT_EQ(plant["missing_commands"], 0) << plant.dump(2);
  ASSERT_GE(r.rows.size(), 11000u);
  const double after = MaxAbsRollAfter(r.rows, 60.0);
  std::printf("paper-controlled on the sensor chain, 120 s lockstep: |phi| max after 60 s %.3f deg, "
              "final %.3f deg; wall %.1f s\n", after / kDeg, r.rows.back().phi / kDeg, r.wall_s);
  EXPECT_LT(after, 1.0 * kDeg);
  // The estimate columns: measured (not a copy of the truth), close to it, the bias tracked.
  double sum2 = 0, worst = 0, bias_worst = 0;
  std::size_t unknown = 0;
  for (const auto& row : r.rows) {
    if (!std::isfinite(row.phi_hat) || !std::isfinite(row.gyro_bias) || !std::isfinite(row.gyro_bias_hat)) ++unknown;
    const double e = row.phi_hat - row.phi;
    sum2 += e * e;
    worst = std::max(worst, std::abs(e));
    bias_worst = std::max(bias_worst, std::abs(row.gyro_bias_hat - row.gyro_bias));
  }
  const double rms = std::sqrt(sum2 / static_cast<double>(r.rows.size()));
  std::printf("estimate - true roll: rms %.3f deg, max %.3f deg; bias estimate error max %.3f deg/s\n",
              rms / kDeg, worst / kDeg, bias_worst / kDeg);
  EXPECT_EQ(unknown, 0u) << "rows without the estimate or the bias";
  EXPECT_GT(rms, 0.0) << "the controller is given the estimate, not the truth";
  EXPECT_LT(rms, 0.2 * kDeg);
  EXPECT_LT(bias_worst, 0.5 * kDeg) << "far off: the bias columns do not carry the chain's";
}

// The speed read 10 % high and 10 % low (a wheel radius off by 10 %), the shipped schedule:
// the paper's controlled run and constant speeds of 0.5, 1, 2 and 4 m/s stay up.
TEST(SensorsThroughTheServices, SpeedReadTenPercentHighOrLowStaysUp) {
  int domain = kDomainSensorsSpeedScale;
  for (const char* scale : {"1.1", "0.9"}) {
    const LockstepRun paper = Lockstep("paper-controlled", domain, {"--sensors", "--speed-scale", scale}, 10.5);
    ASSERT_TRUE(paper.summary["plant"].is_object()) << paper.summary.dump(2);
    EXPECT_FALSE(paper.summary["plant"]["fallen"].get<bool>()) << scale << paper.summary.dump(2);
    std::printf("speed x%s paper-controlled: |phi| final %.3f deg\n", scale,
                paper.summary["plant"]["phi_final_rad"].get<double>() / kDeg);
    for (const double v : {0.5, 1.0, 2.0, 4.0}) {
      const std::string file = ConstantSpeedScenario(v, 60.0);
      const LockstepRun r = Lockstep(file, domain, {"--sensors", "--speed-scale", scale}, 60.0);
      std::filesystem::remove(file);
      ASSERT_TRUE(r.summary["plant"].is_object()) << r.summary.dump(2);
      EXPECT_FALSE(r.summary["plant"]["fallen"].get<bool>()) << scale << " " << v;
      std::printf("speed x%s at %.1f m/s: |phi| max after 30 s %.3f deg\n", scale, v,
                  MaxAbsRollAfter(r.rows, 30.0) / kDeg);
    }
  }
}

// The plant refuses --speed-scale without --sensors (it scales the simulated encoder).
TEST(SensorsThroughTheServices, SpeedScaleNeedsTheSensors) {
  Process p({BinDir() + "/riderless-plant", "--scenario", "paper-controlled", "--gains-vector",
             "30.83,-2.201,7.938,-0.772", "--speed-scale", "1.1"});
  EXPECT_EQ(p.Wait(20s), 2) << p.Describe();
}

// The estimate's columns go in a record: without --record there is nowhere to put them (usage).
TEST(SensorsThroughTheServices, RecordEstimateNeedsARecord) {
  Process run({BinDir() + "/riderless", "run", "--scenario", "paper-controlled", "--record-estimate"});
  EXPECT_EQ(run.Wait(20s), 2) << run.Describe();
  Process plant({BinDir() + "/riderless-plant", "--scenario", "paper-controlled", "--gains-vector",
                 "30.83,-2.201,7.938,-0.772", "--record-estimate"});
  EXPECT_EQ(plant.Wait(20s), 2) << plant.Describe();
}

}  // namespace
}  // namespace riderless::testing
