// SDPA 7.3.16 backend (libsdpa-dev), fed through its C++ class SDPA.
// SDPA's primal is our form exactly: min Σ cᵢxᵢ s.t. X = Σ Fᵢxᵢ − F₀ ⪰ 0. SDPA keeps the
// Schur complement sparse when the problem's aggregate sparsity allows it and factors it
// with MUMPS; for the gridded LMIs (each grid point couples only with its neighbours) this
// is what makes its cost grow linearly with the grid size.

#include <algorithm>
#include <chrono>
#include <iterator>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sdpa_call.h>

#include "riderless/gains/sdp_solver.h"
#include "sdpa_threads.h"
#include "stdout_capture.h"

// OpenBLAS (linked statically for SDPA) runs its small kernels on worker threads that
// spin; on these problems one thread is faster (N = 100: 2.5 s instead of 3.3 s wall, and
// a third of the CPU). Weak, so another BLAS still links.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" int openblas_get_num_threads(void) __attribute__((weak));

namespace riderless::gains {
namespace {

// Which SDPA block each of the problem's blocks goes into, and where in it.
struct Packing {
  std::vector<int> super_of, offset_of, super_size;
};

// SDPA forms the Schur complement block by block, over every pair of unknowns that appear
// in a block together, with a lock and a job per pair (and in 7.3.16 fresh threads per block
// and iteration, see sdpa_threads.h). Blocks that share their unknowns are cheaper as one:
// the two rate LMIs (±ρ) of a segment end have the same 24 unknowns (300 pairs each, 300
// together). So consecutive blocks
// are packed into one (block-diagonal: PSD iff each diagonal block is, the same problem)
// while that does not add pairs, up to kMaxRows rows. The LMI builder puts blocks with the
// same unknowns next to each other.
Packing PackBlocks(const SdpProblem& problem) {
  // Measured (CPU of the N = 100 solve, a loaded 2-core VM): 8 rows 0.63–0.96 s in 41
  // iterations; 12: 0.93 s; 16: 1.22 s in 46; 40: 0.98–1.04 s in 45. Small blocks keep
  // SDPA's dense per-block work (factorisations, step length) small; 8 still joins the ±ρ
  // pair of each rate LMI.
  constexpr int kMaxRows = 8;
  const int nb = problem.num_blocks();
  std::vector<std::vector<int>> vars(static_cast<std::size_t>(nb));
  for (const SdpEntry& e : problem.entries()) {  // sorted by var: each list comes out sorted
    auto& v = vars[static_cast<std::size_t>(e.block)];
    if (e.var > 0 && (v.empty() || v.back() != e.var)) v.push_back(e.var);
  }
  auto pairs = [](std::size_t k) { return k * (k + 1) / 2; };
  Packing p;
  p.super_of.resize(static_cast<std::size_t>(nb));
  p.offset_of.resize(static_cast<std::size_t>(nb));
  std::vector<int> current;  // the unknowns of the open super-block
  for (int b = 0; b < nb; ++b) {
    const int size = problem.block_sizes()[static_cast<std::size_t>(b)];
    const auto& v = vars[static_cast<std::size_t>(b)];
    std::vector<int> joined;
    std::set_union(current.begin(), current.end(), v.begin(), v.end(), std::back_inserter(joined));
    const bool join = !p.super_size.empty() && p.super_size.back() + size <= kMaxRows &&
                      pairs(joined.size()) <= pairs(current.size()) + pairs(v.size());
    if (join) {
      current = std::move(joined);
    } else {
      p.super_size.push_back(0);
      current = v;
    }
    p.super_of[static_cast<std::size_t>(b)] = static_cast<int>(p.super_size.size()) - 1;
    p.offset_of[static_cast<std::size_t>(b)] = p.super_size.back();
    p.super_size.back() += size;
  }
  return p;
}

class SdpaSolver final : public SdpSolver {
 public:
  std::string name() const override { return "sdpa"; }

  SdpSolution Solve(const SdpProblem& problem, const SdpSolverOptions& options) const override {
    const auto start = std::chrono::steady_clock::now();
    const Stopwatch setup_time;
    SDPA sdpa;
    sdpa.setParameterType(SDPA::PARAMETER_DEFAULT);
    sdpa.setParameterMaxIteration(options.max_iterations);
    // SDPA starts from X = Y = λ*·I; its default λ* = 100 is too small for these LMIs (the
    // first step fails: "step length is too short"); 1e4 covers the scale of Y and t.
    sdpa.setParameterLambdaStar(1e4);
    sdpa.setDisplay(options.verbose ? stderr : nullptr);
    sdpa.setResultFile(nullptr);
    sdpa.setNumThreads(1);

    const int m = problem.num_variables();
    const Packing pack = PackBlocks(problem);
    const std::vector<int>& super_of = pack.super_of;
    const std::vector<int>& offset_of = pack.offset_of;
    const std::vector<int>& super_size = pack.super_size;
    sdpa.inputConstraintNumber(m);
    sdpa.inputBlockNumber(static_cast<int>(super_size.size()));
    for (size_t b = 0; b < super_size.size(); ++b) {
      sdpa.inputBlockSize(static_cast<int>(b) + 1, super_size[b]);
      sdpa.inputBlockType(static_cast<int>(b) + 1, SDPA::SDP);
    }
    sdpa.initializeUpperTriangleSpace();
    for (int i = 0; i < m; ++i) sdpa.inputCVec(i + 1, problem.objective()[i]);
    for (const SdpEntry& e : problem.entries()) {
      const int o = offset_of[e.block];
      sdpa.inputElement(e.var, super_of[e.block] + 1, o + e.row + 1, o + e.col + 1, e.value);
    }
    sdpa.initializeUpperTriangle();
    const StepTime setup = setup_time.Elapsed();
    const Stopwatch iterate;
    const int blas_threads = openblas_get_num_threads ? openblas_get_num_threads() : 0;
    if (openblas_set_num_threads) openblas_set_num_threads(1);
    {
      // SDPA prints its warnings ("step length is too short") on stdout.
      internal::StdoutCapture capture(options.verbose);
      internal::InlineSdpaThreads inline_threads;
      sdpa.initializeSolve();
      sdpa.solve();
    }
    if (openblas_set_num_threads && blas_threads > 0) openblas_set_num_threads(blas_threads);
    const StepTime iterated = iterate.Elapsed();

    SdpSolution s;
    s.setup = setup;
    s.iterate = iterated;
    const double* x = sdpa.getResultXVec();
    s.x.assign(x, x + m);
    s.primal_objective = sdpa.getPrimalObj();
    s.dual_objective = sdpa.getDualObj();
    s.iterations = sdpa.getIteration();
    char phase[64] = {0};
    sdpa.getPhaseString(phase);
    s.native_status = phase;
    while (!s.native_status.empty() && s.native_status.back() == ' ') s.native_status.pop_back();
    // SDPA's phase enum is named for the equality-form problem ("p") and our LMI form ("d"),
    // the opposite of its phase *strings* (an infeasible LMI reports the value pUNBD and the
    // string "dUNBD"), so this maps by value, checked on small problems in sdp_solver_test.
    switch (sdpa.getPhaseValue()) {
      case SDPA::pdOPT: s.status = SdpStatus::kOptimal; break;
      case SDPA::pFEAS:
      case SDPA::dFEAS:
      case SDPA::pdFEAS: s.status = SdpStatus::kFeasible; break;  // the caller verifies x
      case SDPA::pUNBD:
      case SDPA::pFEAS_dINF:
      case SDPA::pdINF: s.status = SdpStatus::kInfeasible; break;
      case SDPA::dUNBD:
      case SDPA::pINF_dFEAS: s.status = SdpStatus::kUnbounded; break;
      default: s.status = SdpStatus::kNotConverged; break;
    }
    sdpa.terminate();
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s;
  }
};

}  // namespace

std::unique_ptr<SdpSolver> MakeSdpaSolver() { return std::make_unique<SdpaSolver>(); }

}  // namespace riderless::gains
