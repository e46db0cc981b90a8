// Control-law compute per period: K(v) from the schedule (paper interpolation: Y and K̄
// linear, K = K̄·Y⁻¹) and u = K·x with saturation. Target: well under 1 µs, no allocation.

#include <benchmark/benchmark.h>

#include "riderless/controller/gain_scheduled_controller.h"
#include "riderless/gains/gain_schedule.h"

#ifndef RIDERLESS_DEFAULT_GAINS
#error "RIDERLESS_DEFAULT_GAINS must name the shipped schedule"
#endif

namespace {

void BM_ControlLawUpdate(benchmark::State& st) {
  using namespace riderless;
  const auto schedule = gains::ParseGainScheduleFile(RIDERLESS_DEFAULT_GAINS);
  controller::GainScheduledController c(0);
  c.Publish(std::make_unique<controller::ActiveSchedule>(schedule, schedule.design.actuator_limit));
  controller::ControlOutput out;
  double v = 1.0;
  for (auto _ : st) {
    v = v > 4.9 ? 0.3 : v + 0.0137;  // walk across the grid: every segment gets its turn
    benchmark::DoNotOptimize(c.Update({0.01, -0.005, 0.02, 0.01, v}, out));
    benchmark::DoNotOptimize(out.torque);
  }
}
BENCHMARK(BM_ControlLawUpdate);

}  // namespace
