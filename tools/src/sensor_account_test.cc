// The sensor run's account: its numbers come out of the record's estimate columns, the figure
// draws the estimate against the truth, and the prototype's chain, on the same simulated
// sensors in-process, drifts where the estimator does not.

#include "sensor_account.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "slap_account.h"

namespace riderless::tools {
namespace {

const std::string kSchedules = RIDERLESS_GAINS_SCHEDULES;
constexpr double kRad = M_PI / 180.0;

// 120 s at 10 ms: the true roll −2.25° decaying, the estimate 0.02° above it with a 0.1°
// spike at 30 s; a bias drifting linearly from 0.05 to 0.17 °/s, its estimate 0.001 °/s low
// after 10 s.
plant::Record MadeUpRun() {
  plant::Record r;
  r.estimate = true;
  for (int i = 0; i < 12000; ++i) {
    const double t = i * 0.01;
    plant::RecordRow row{t, -2.25 * std::exp(-0.5 * t) * kRad, 0, 0, 0, 1.0, 0.1, 0.1 * std::cos(t), 0, 0,
                         0, 0, 0, 0, 0, plant::CommandSample::Status::kFresh};
    row.phi_hat = row.phi + (i == 3000 ? 0.1 : 0.02) * kRad;
    row.phi_dot_hat = row.phi_dot + 0.2 * kRad;
    row.delta_dot_hat = row.delta_dot - 2.0 * kRad;
    row.v_hat = i == 500 ? 1.05 : 1.0;
    row.delta_hat = row.delta;
    row.gyro_bias = (0.05 + 0.001 * t) * kRad;
    row.gyro_bias_hat = row.gyro_bias - (t < 10 ? 0.01 : 0.001) * kRad;
    r.rows.push_back(row);
  }
  return r;
}

TEST(SensorAccountTest, TheNumbersComeFromTheRecordsEstimateColumns) {
  const SensorRunStats s = MeasureSensorRun(MadeUpRun(), 10.0, 60.0);
  EXPECT_NEAR(s.t_end, 119.99, 1e-9);
  EXPECT_NEAR(s.phi0_deg, -2.25, 1e-12);
  EXPECT_NEAR(s.phi_at_settle_deg, -2.25 * std::exp(-5.0), 1e-9);
  EXPECT_NEAR(s.max_phi_after_settle_deg, 2.25 * std::exp(-5.0), 1e-9);
  EXPECT_NEAR(s.max_phi_after_late_deg, 2.25 * std::exp(-30.0), 1e-15);
  EXPECT_NEAR(s.error_max_deg, 0.1, 1e-9);
  EXPECT_NEAR(s.error_rms_deg, std::sqrt((11999 * 0.02 * 0.02 + 0.01) / 12000), 1e-9);
  EXPECT_NEAR(s.error_mean_late_deg, (10999 * 0.02 + 0.1) / 11000, 1e-9);
  EXPECT_NEAR(s.rate_error_rms_deg_s, 0.2, 1e-9);
  EXPECT_NEAR(s.steer_rate_error_rms_deg_s, 2.0, 1e-9);
  EXPECT_NEAR(s.speed_error_max_pct, 5.0, 1e-9);
  EXPECT_NEAR(s.bias_start_deg_s, 0.05, 1e-12);
  EXPECT_NEAR(s.bias_end_deg_s, 0.05 + 0.11999, 1e-9);
  EXPECT_NEAR(s.bias_error_end_deg_s, -0.001, 1e-9);
  EXPECT_NEAR(s.bias_error_max_late_deg_s, 0.001, 1e-9);
  EXPECT_NEAR(s.torque_max, 0.1, 1e-6);
  const auto j = SensorRunStatsJson(s);
  EXPECT_NEAR(j["roll_error_max_deg"].get<double>(), 0.1, 1e-9);
  // A run shorter than the late window has no figure for it: null, not 0.
  const SensorRunStats short_run = MeasureSensorRun(MadeUpRun(), 10.0, 200.0);
  EXPECT_TRUE(std::isnan(short_run.max_phi_after_late_deg));
  EXPECT_TRUE(SensorRunStatsJson(short_run)["max_abs_phi_after_late_deg"].is_null());
}

TEST(SensorAccountTest, ARecordWithoutTheEstimateIsRefusedByName) {
  plant::Record r = MadeUpRun();
  r.estimate = false;
  try {
    MeasureSensorRun(r);
    ADD_FAILURE() << "measured a record without the estimate";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--record-estimate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SensorPlotScript(r, "x.png", {}), std::invalid_argument);
  EXPECT_THROW(MeasureSensorRun(plant::Record{plant::RecordColumns::kStandard, true, {}}), std::invalid_argument);
}

TEST(SensorAccountTest, TheFigureDrawsTheEstimateAgainstTheTruth) {
  const plant::Record run = MadeUpRun();
  SensorPlotOptions o;
  o.title = "made up";
  const std::string plain = SensorPlotScript(run, "x.png", o);
  EXPECT_NE(plain.find("roll angle: true"), std::string::npos);
  EXPECT_NE(plain.find("using 1:3 with lines lw 1 lc rgb '#ff7f0e' title 'estimated'"), std::string::npos);
  EXPECT_NE(plain.find("gyro bias: true (drifting) and estimated"), std::string::npos);
  EXPECT_EQ(plain.find("the prototype chain"), std::string::npos);
  // The data: 12000 rows thinned to every other one, eleven columns each.
  const std::size_t from = plain.find("$run << EOD\n") + 12, to = plain.find("EOD\n", from);
  ASSERT_LT(from, to);
  const std::string block = plain.substr(from, to - from);
  EXPECT_EQ(std::count(block.begin(), block.end(), '\n'), 6000);
  EXPECT_EQ(std::count(block.begin(), block.begin() + static_cast<long>(block.find('\n')), ' '), 11);
  o.prototype = &run;
  o.prototype_label = "the prototype chain, fell at 30.3 s";
  const std::string both = SensorPlotScript(run, "x.png", o);
  EXPECT_NE(both.find("title 'true, the prototype chain, fell at 30.3 s'"), std::string::npos) << both.substr(0, 200);
}

// The contrast the report draws: on the same simulated sensors and schedule, the prototype's
// integrating chain lets the true roll drift away, the estimator holds it.
TEST(SensorAccountTest, ThePrototypeChainDriftsWhereTheEstimatorDoesNot) {
  const gains::GainSchedule s = gains::ParseGainScheduleFile(kSchedules + "/paper-prototype.json");
  const PrototypeChainRun proto = SimulatePrototypeChain("paper-controlled", s, 60.0);
  ASSERT_FALSE(proto.record.rows.empty());
  double proto_late = 0.0;
  for (const auto& r : proto.record.rows) {
    if (r.t >= 10.0) proto_late = std::max(proto_late, std::abs(r.phi));
  }
  EXPECT_TRUE(proto.fallen || proto_late > 5 * kRad) << proto_late / kRad;
  if (proto.fallen) {
    EXPECT_LT(proto.t_end, 60.0);
  }
  plant::Scenario sc = plant::LoadScenario("paper-controlled");
  sc.duration = 60.0;
  plant::SimulatorConfig config;
  config.sensors.enabled = true;
  const plant::Record run = SimulateScenario(sc, s, config);
  const SensorRunStats kalman = MeasureSensorRun(run);
  EXPECT_NEAR(kalman.t_end, 59.99, 1e-9) << "upright to the end";
  EXPECT_LT(kalman.max_phi_after_settle_deg, 1.0);
  EXPECT_GT(kalman.error_rms_deg, 0.0) << "the sensors measure, they do not copy";
  EXPECT_LT(kalman.error_rms_deg, 0.2);
  // The bias estimate wanders (tuned for the loop, docs/sensors.md) but about the truth: its
  // mean error after the settling is a small part of the bias (0.05 °/s at the start).
  double sum = 0.0;
  int n = 0;
  for (const auto& r : run.rows) {
    if (r.t < 10.0) continue;
    sum += (r.gyro_bias_hat - r.gyro_bias) / kRad;
    ++n;
  }
  EXPECT_LT(std::abs(sum / n), 0.01) << "mean bias error, °/s";
  EXPECT_LT(kalman.bias_error_max_late_deg_s, 0.1);
}

}  // namespace
}  // namespace riderless::tools
