// DSDP 5.8 backend (libdsdp-dev), fed through its C API (dsdp5.h).
// DSDP solves   max bᵀy  s.t. C − Σ yᵢAᵢ ⪰ 0   (a dual-scaling method on this problem),
// so ours (min cᵀx, Σ xᵢFᵢ − F₀ ⪰ 0) maps to y = x, b = −c, Aᵢ = −Fᵢ, C = −F₀.
// DSDP stores each data matrix in "vech" packed lower-triangular order, (i ≥ j) at
// i(i+1)/2 + j, and keeps pointers to the arrays it is given: they must outlive the solve.

#include <chrono>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include <dsdp/dsdp5.h>
}

#include "riderless/gains/sdp_solver.h"
#include "stdout_capture.h"

namespace riderless::gains {
namespace {

class DsdpSolver final : public SdpSolver {
 public:
  std::string name() const override { return "dsdp"; }

  SdpSolution Solve(const SdpProblem& problem, const SdpSolverOptions& options) const override {
    const auto start = std::chrono::steady_clock::now();
    const Stopwatch setup_time;
    const int m = problem.num_variables();
    const int nblocks = problem.num_blocks();
    const auto& entries = problem.entries();

    // One (indices, values) pair per (block, variable) data matrix, kept alive until
    // DSDPDestroy. Entries are sorted by (var, block, row, col).
    struct DataMatrix {
      int block, var;
      std::vector<int> index;
      std::vector<double> value;
    };
    std::vector<DataMatrix> data;
    for (size_t e = 0; e < entries.size();) {
      DataMatrix d{entries[e].block, entries[e].var, {}, {}};
      while (e < entries.size() && entries[e].var == d.var && entries[e].block == d.block) {
        const int i = entries[e].col;  // lower triangle: row index ≥ column index
        const int j = entries[e].row;
        d.index.push_back(i * (i + 1) / 2 + j);
        d.value.push_back(-entries[e].value);
        ++e;
      }
      data.push_back(std::move(d));
    }

    DSDP dsdp;
    SDPCone cone;
    std::string log;
    SdpSolution s;
    int info = DSDPCreate(m, &dsdp);
    info = info || DSDPCreateSDPCone(dsdp, nblocks, &cone);
    for (int b = 0; b < nblocks && info == 0; ++b) {
      info = SDPConeSetBlockSize(cone, b, problem.block_sizes()[b]);
    }
    for (int i = 0; i < m && info == 0; ++i) {
      info = DSDPSetDualObjective(dsdp, i + 1, -problem.objective()[i]);
    }
    for (const DataMatrix& d : data) {
      if (info != 0) break;
      info = SDPConeSetASparseVecMat(cone, d.block, d.var, problem.block_sizes()[d.block], 1.0,
                                     0, d.index.data(), d.value.data(),
                                     static_cast<int>(d.index.size()));
    }
    DSDPSetGapTolerance(dsdp, 1e-7);
    DSDPSetMaxIts(dsdp, options.max_iterations);
    DSDPSetStandardMonitor(dsdp, options.verbose ? 1 : 0);
    {
      internal::StdoutCapture capture(options.verbose);
      s.setup = setup_time.Elapsed();
      const Stopwatch iterate;
      if (info == 0) info = DSDPSetup(dsdp);
      if (info == 0) info = DSDPSolve(dsdp);
      s.iterate = iterate.Elapsed();
      log = capture.Finish();
    }
    DSDPTerminationReason reason = CONTINUE_ITERATING;
    DSDPSolutionType type = DSDP_PDUNKNOWN;
    s.x.assign(m, 0.0);
    if (info == 0) {
      DSDPStopReason(dsdp, &reason);
      DSDPGetSolutionType(dsdp, &type);
      DSDPGetY(dsdp, s.x.data(), m);
      DSDPGetIts(dsdp, &s.iterations);
      double ddobj = 0.0, ppobj = 0.0;
      DSDPGetDObjective(dsdp, &ddobj);
      DSDPGetPObjective(dsdp, &ppobj);
      s.primal_objective = -ddobj;
      s.dual_objective = -ppobj;
    }
    std::ostringstream native;
    native << "info " << info << ", stop reason " << static_cast<int>(reason)
           << ", solution type " << static_cast<int>(type);
    s.native_status = native.str();
    // DSDP solves with an infeasibility variable r (C − Σ yᵢAᵢ + r·I ⪰ 0 penalised in the
    // objective); a problem with no solution ends "converged" with r > 0.
    double r = 0.0;
    if (info == 0) DSDPGetR(dsdp, &r);
    native << ", r " << r;
    s.native_status = native.str();
    if (info != 0) {
      s.status = SdpStatus::kNotConverged;
    } else if (r > 1e-6) {
      s.status = SdpStatus::kInfeasible;
    } else if (type == DSDP_INFEASIBLE) {
      s.status = SdpStatus::kInfeasible;
    } else if (type == DSDP_UNBOUNDED) {
      s.status = SdpStatus::kUnbounded;
    } else if (reason == DSDP_CONVERGED && type == DSDP_PDFEASIBLE) {
      s.status = SdpStatus::kOptimal;
    } else {
      s.status = SdpStatus::kNotConverged;
    }
    DSDPDestroy(dsdp);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s;
  }
};

}  // namespace

std::unique_ptr<SdpSolver> MakeDsdpSolver() { return std::make_unique<DsdpSolver>(); }

}  // namespace riderless::gains
