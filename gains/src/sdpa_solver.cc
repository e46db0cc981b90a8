// SDPA 7.3.16 backend (libsdpa-dev), fed through its C++ class SDPA.
// SDPA's primal is our form exactly: min Σ cᵢxᵢ s.t. X = Σ Fᵢxᵢ − F₀ ⪰ 0. SDPA keeps the
// Schur complement sparse when the problem's aggregate sparsity allows it and factors it
// with MUMPS; for the gridded LMIs (each grid point couples only with its neighbours) this
// is what makes its cost grow linearly with the grid size.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sdpa_call.h>

#include "riderless/gains/sdp_solver.h"
#include "stdout_capture.h"

// OpenBLAS (linked statically for SDPA) runs its small kernels on worker threads that
// spin; on these problems one thread is faster (N = 100: 2.5 s instead of 3.3 s wall, and
// a third of the CPU). Weak, so another BLAS still links.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));
extern "C" int openblas_get_num_threads(void) __attribute__((weak));

namespace riderless::gains {
namespace {

class SdpaSolver final : public SdpSolver {
 public:
  std::string name() const override { return "sdpa"; }

  SdpSolution Solve(const SdpProblem& problem, const SdpSolverOptions& options) const override {
    const auto start = std::chrono::steady_clock::now();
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
    // SDPA 7.3 starts a thread per block and iteration (even with one thread set): with
    // ~8 small blocks per grid point, thread start-up is a large share of the time (40,000
    // clone() calls for N = 100 in strace). So consecutive
    // blocks are packed into super-blocks of up to kSuperBlock rows — a block-diagonal
    // matrix is PSD iff each diagonal block is, so the problem is the same.
    constexpr int kSuperBlock = 24;  // measured: 12 → 1.4 s, 24 → 1.2 s, 48 → 1.9 s CPU (N = 100)
    std::vector<int> super_of(problem.num_blocks()), offset_of(problem.num_blocks());
    std::vector<int> super_size;
    for (int b = 0; b < problem.num_blocks(); ++b) {
      const int size = problem.block_sizes()[b];
      if (super_size.empty() || super_size.back() + size > kSuperBlock) super_size.push_back(0);
      super_of[b] = static_cast<int>(super_size.size()) - 1;
      offset_of[b] = super_size.back();
      super_size.back() += size;
    }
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
    const int blas_threads = openblas_get_num_threads ? openblas_get_num_threads() : 0;
    if (openblas_set_num_threads) openblas_set_num_threads(1);
    {
      // SDPA prints its warnings ("step length is too short") on stdout.
      internal::StdoutCapture capture(options.verbose);
      sdpa.initializeSolve();
      sdpa.solve();
    }
    if (openblas_set_num_threads && blas_threads > 0) openblas_set_num_threads(blas_threads);

    SdpSolution s;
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
