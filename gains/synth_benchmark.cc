// Solve time of the paper's gridded LMI problem (eqs. 7-10, default riderless-synth settings
// on [0.2, 5] m/s) against the grid size N, per SDP solver. One solve per measurement (they
// take seconds); the counters give the solver's iterations and the problem size. CPU time is
// the whole process's (SDPA computes in threads it starts per block).
//   riderless_gains_synth_benchmark --benchmark_filter='dsdp'
// CSDP forms and factors the dense m×m Schur complement (m = 15(N+1)), so its cost grows
// like N³: N = 1000 (m = 15015, a 1.8 GB matrix, ~1e12 flop per iteration) is left out.

#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "riderless/gains/lmi_synthesis.h"
#include "riderless/gains/sdp_solver.h"

namespace {

using namespace riderless::gains;

void BM_SolveLmi(benchmark::State& state, const std::string& solver_name) {
  const int n = static_cast<int>(state.range(0));
  SynthesisOptions o;
  o.v_min = 0.2;
  o.grid_intervals = n;
  std::vector<double> speeds;
  for (int j = 0; j <= n; ++j) speeds.push_back(o.v_min + (o.v_max - o.v_min) * j / n);
  const LmiProblem p = BuildLmiProblem(riderless::model::PaperPrototype(), speeds, o);
  const auto solver = MakeSdpSolver(solver_name);
  SdpSolution s;
  for (auto _ : state) {
    s = solver->Solve(p.sdp, {});
    benchmark::DoNotOptimize(s.x.data());
  }
  state.counters["iterations"] = s.iterations;
  state.counters["unknowns"] = p.sdp.num_variables();
  state.counters["blocks"] = p.sdp.num_blocks();
  state.counters["optimal"] = s.status == SdpStatus::kOptimal ? 1 : 0;
  state.SetLabel(s.native_status);
}

void Register() {
  for (const char* solver : {"dsdp", "sdpa", "csdp"}) {
    auto* b = benchmark::RegisterBenchmark((std::string("BM_SolveLmi/") + solver).c_str(),
                                           BM_SolveLmi, std::string(solver));
    b->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime()->MeasureProcessCPUTime();
    for (int n : {100, 200, 400, 1000}) {
      if (std::string(solver) == "csdp" && n > 400) continue;
      b->Arg(n);
    }
  }
}

const int registered = (Register(), 0);

}  // namespace
