// SDPA 7.3.16 backend (libsdpa-dev), fed through its C++ class SDPA.
// SDPA's primal is our form exactly: min Σ cᵢxᵢ s.t. X = Σ Fᵢxᵢ − F₀ ⪰ 0. SDPA keeps the
// Schur complement sparse when the problem's aggregate sparsity allows it and factors it
// with MUMPS; for the gridded LMIs (each grid point couples only with its neighbours) this
// is what makes its cost grow linearly with the grid size.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <sdpa_call.h>

#include "riderless/gains/sdp_solver.h"
#include "stdout_capture.h"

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
    const int nblocks = problem.num_blocks();
    sdpa.inputConstraintNumber(m);
    sdpa.inputBlockNumber(nblocks);
    for (int b = 0; b < nblocks; ++b) {
      sdpa.inputBlockSize(b + 1, problem.block_sizes()[b]);
      sdpa.inputBlockType(b + 1, SDPA::SDP);
    }
    sdpa.initializeUpperTriangleSpace();
    for (int i = 0; i < m; ++i) sdpa.inputCVec(i + 1, problem.objective()[i]);
    for (const SdpEntry& e : problem.entries()) {
      sdpa.inputElement(e.var, e.block + 1, e.row + 1, e.col + 1, e.value);
    }
    sdpa.initializeUpperTriangle();
    {
      // SDPA prints its warnings ("step length is too short") on stdout.
      internal::StdoutCapture capture(options.verbose);
      sdpa.initializeSolve();
      sdpa.solve();
    }

    SdpSolution s;
    const double* x = sdpa.getResultXVec();
    s.x.assign(x, x + m);
    s.primal_objective = sdpa.getPrimalObj();
    s.dual_objective = sdpa.getDualObj();
    s.iterations = sdpa.getIteration();
    char phase[64] = {0};
    sdpa.getPhaseString(phase);
    s.native_status = phase;
    switch (sdpa.getPhaseValue()) {
      case SDPA::pdOPT: s.status = SdpStatus::kOptimal; break;
      case SDPA::pINF_dFEAS:
      case SDPA::pdINF:
      case SDPA::dUNBD: s.status = SdpStatus::kInfeasible; break;  // our LMIs are SDPA's primal
      case SDPA::pFEAS_dINF:
      case SDPA::pUNBD: s.status = SdpStatus::kUnbounded; break;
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
