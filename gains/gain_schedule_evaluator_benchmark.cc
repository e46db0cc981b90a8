// K(v) per control period: GainScheduleEvaluator::Evaluate on the shipped paper schedule
// (target < 1 µs). Also the linear-K variant and a non-uniform grid (binary search).

#include <benchmark/benchmark.h>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"

namespace {

using namespace riderless::gains;

GainSchedule Shipped() {
  return ParseGainScheduleFile(RIDERLESS_GAINS_SCHEDULES "/paper-prototype.json");
}

void Run(benchmark::State& state, const GainSchedule& s) {
  const GainScheduleEvaluator e(s);
  const double lo = s.speeds.front(), hi = s.speeds.back();
  double v = lo;
  const double dv = (hi - lo) / 997.0;
  for (auto _ : state) {
    const GainAt g = e.Evaluate(v);
    benchmark::DoNotOptimize(g);
    v += dv;
    if (v > hi) v = lo;
  }
}

void BM_EvaluatePaper(benchmark::State& state) { Run(state, Shipped()); }
BENCHMARK(BM_EvaluatePaper);

void BM_EvaluateLinearK(benchmark::State& state) {
  GainSchedule s = Shipped();
  s.interpolation = Interpolation::kLinearK;
  Run(state, s);
}
BENCHMARK(BM_EvaluateLinearK);

void BM_EvaluateNonUniformGrid(benchmark::State& state) {
  GainSchedule s = Shipped();
  s.speeds[1] = 0.5 * (s.speeds[1] + s.speeds[0]);  // makes the grid non-uniform
  Run(state, s);
}
BENCHMARK(BM_EvaluateNonUniformGrid);

}  // namespace
