// The paper's slap offline through the shipped schedule (the controller's own class, the
// exact state, as `riderless run --scenario paper-slap` closes it) with every command taken
// 0, 5 and 9 ms after its state: the bicycle feels the latency (issue 26, item 1), where the
// real-time runs the issue reports leaned 6.451° whatever the delay.

#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "sensor_run.h"

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SensorRunResult Slap(double latency_us) {
  SensorRunSpec spec;
  spec.scenario = "paper-slap";
  spec.sensors = SensorConfig{};  // off: the exact state, as the paper's runs
  spec.duration_s = 10.5;
  spec.latency_us = latency_us;
  return RunWithSensors(spec);
}

TEST(LatencyFelt, TheSlapThroughTheShippedScheduleLeansFurtherWithLatency) {
  const SensorRunResult r0 = Slap(0), r5 = Slap(5000), r9 = Slap(9000);
  std::printf("paper-slap, shipped schedule, offline: roll peak %.3f° at %.2f s (0 ms), "
              "%.3f° at %.2f s (5 ms), %.3f° at %.2f s (9 ms); at the torque limit %.2f, %.2f, %.2f s\n",
              r0.phi_peak / kDeg, r0.t_peak, r5.phi_peak / kDeg, r5.t_peak,
              r9.phi_peak / kDeg, r9.t_peak, r0.saturated_s, r5.saturated_s, r9.saturated_s);
  for (const SensorRunResult* r : {&r0, &r5, &r9}) EXPECT_FALSE(r->fallen);
  // The least-gain schedule answers the slap gently (never at the limit) and slowly (the peak
  // comes 0.6 s after the pulse), so a few milliseconds of each command's age move the peak by
  // thousandths of a degree (−6.393°, −6.396°, −6.399° when written): different, and further
  // with each millisecond. (The walking-pace gain of command_delay_test: hundredths.)
  EXPECT_LT(r5.phi_peak, r0.phi_peak - 0.002 * kDeg);
  EXPECT_LT(r9.phi_peak, r5.phi_peak - 0.002 * kDeg);
}

}  // namespace
}  // namespace riderless::plant
