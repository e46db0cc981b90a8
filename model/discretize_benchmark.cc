// One exact ZOH discretization at a new speed: what the plant pays per 10 ms period when v
// changes.
#include <benchmark/benchmark.h>

#include "riderless/model/discretize.h"
#include "riderless/model/model_loader.h"

namespace {

using riderless::model::DiscreteModel;
using riderless::model::LpvModel;

void BM_DiscretizeZoh(benchmark::State& state, const char* spec) {
  const LpvModel model = riderless::model::LoadModel(spec);
  DiscreteModel d;
  double v = 1.7;
  for (auto _ : state) {
    riderless::model::DiscretizeZoh(model, v, 0.01, &d);
    benchmark::DoNotOptimize(d);
    v = v > 1.0 ? v - 1e-4 : 1.7;  // a coasting bicycle: a new speed every call
  }
}
BENCHMARK_CAPTURE(BM_DiscretizeZoh, paper, "paper");
BENCHMARK_CAPTURE(BM_DiscretizeZoh, benchmark, "benchmark");

}  // namespace
