// One 10 ms plant period: read, command, write, advance (exact ZOH at a new speed every period,
// as on a coasting run), and the same with the sensor chain on. Target: < 1 µs, no allocation.
#include <cstdint>
#include <optional>

#include <benchmark/benchmark.h>

#include "riderless/model/lpv_model.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/scenario.h"

namespace {

using namespace riderless;

void BM_PlantStep(benchmark::State& state) {
  plant::SimulatorConfig config;
  config.sensors.enabled = state.range(0) != 0;
  // A long coasting run so that the speed (and so Ad, Bd, Ed) changes every period.
  const plant::SpeedProfile profile = plant::SpeedProfile::Coasting(2.1, 0.1, 1e5, 0.5);
  plant::FixedGainCommandSource controller({30.832, -2.201, 7.938, -0.772});
  auto make = [&](std::optional<plant::BicycleSimulator>& sim) {
    sim.emplace(model::PaperPrototype(), profile, plant::RollDisturbance({{0.0, 0.067, -26.0}}),
                model::Vector4(0.01, 0, 0, 0), config);
  };
  // Restart every 1000 periods (10 s, a paper run), outside the timing, so the bicycle is
  // always upright and every period does the full work (a fallen plant's advance() is a no-op).
  std::optional<plant::BicycleSimulator> sim;
  make(sim);
  std::int64_t n = 0;
  for (auto _ : state) {
    if (++n % 1000 == 0) {
      state.PauseTiming();
      make(sim);
      state.ResumeTiming();
    }
    const plant::PlantState s = sim->read();
    sim->write(controller.Command(s).torque);
    sim->advance();
    benchmark::DoNotOptimize(sim->x());
  }
  if (sim->fallen()) state.SkipWithError("the bicycle fell: the benchmark measured no-op steps");
}
BENCHMARK(BM_PlantStep)->Arg(0)->Arg(1)->ArgName("sensors");

// The whole PlantLoop tick (summary, no recorder) as the service runs it.
void BM_PlantLoopTick(benchmark::State& state) {
  const plant::SpeedProfile profile = plant::SpeedProfile::Coasting(2.1, 0.1, 1e5, 0.5);
  plant::BicycleSimulator sim(model::PaperPrototype(), profile, plant::RollDisturbance(),
                              model::Vector4(0.01, 0, 0, 0));
  plant::FixedGainCommandSource controller({30.832, -2.201, 7.938, -0.772});
  plant::RunSummary summary(sim.period());
  plant::PlantLoop loop(sim, controller, summary, nullptr, 1e5);
  for (auto _ : state) benchmark::DoNotOptimize(loop.Tick());
  if (sim.fallen()) state.SkipWithError("the bicycle fell: the benchmark measured no-op steps");
}
BENCHMARK(BM_PlantLoopTick);

}  // namespace
