#pragma once

/// @file
/// One interface over the three SDP solvers Debian ships (CSDP, SDPA, DSDP), each fed
/// through its own C/C++ API. Not for the real-time path. None of the backends is
/// thread-safe (CSDP and DSDP keep global state and print to stdout); call Solve from one
/// thread at a time.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "riderless/gains/sdp_problem.h"
#include "riderless/gains/step_time.h"

namespace riderless::gains {

enum class SdpStatus {
  kOptimal,           ///< converged to the requested accuracy
  kFeasible,          ///< a feasible x, optimality not certified (SDPA pFEAS, CSDP code 3)
  kInfeasible,        ///< the LMIs F(x) ⪰ 0 have no solution (certificate found)
  kUnbounded,         ///< feasible, but cᵀx is unbounded below
  kNotConverged,      ///< stopped early (iterations, numerical trouble); x may be usable
};

/// "optimal", "feasible", "infeasible", "unbounded", "not-converged".
const char* ToString(SdpStatus status);

struct SdpSolverOptions {
  /// Print the solver's own per-iteration log on stderr while it works.
  bool verbose = false;
  int max_iterations = 200;
};

struct SdpSolution {
  SdpStatus status = SdpStatus::kNotConverged;
  std::string native_status;  ///< the solver's own words, e.g. "pdOPT", "return code 0"
  int iterations = 0;
  double seconds = 0.0;       ///< wall time of the solve, set-up of the solver's data included
  StepTime setup;             ///< of which: handing the problem to the solver's data structures
  StepTime iterate;           ///< and the solver's iterations
  double primal_objective = 0.0;  ///< cᵀx at the returned x
  double dual_objective = 0.0;
  std::vector<double> x;          ///< x[i-1] is variable i
};

class SdpSolver {
 public:
  virtual ~SdpSolver() = default;
  /// "csdp", "sdpa" or "dsdp".
  virtual std::string name() const = 0;
  virtual SdpSolution Solve(const SdpProblem& problem, const SdpSolverOptions& options) const = 0;
};

/// The solver called `name` ("csdp", "sdpa", "dsdp"). Throws std::invalid_argument naming
/// the accepted names for anything else.
std::unique_ptr<SdpSolver> MakeSdpSolver(std::string_view name);

/// The accepted names, default first.
std::vector<std::string> SdpSolverNames();

/// The default solver, chosen by measurement (see gains/README.md).
inline constexpr const char* kDefaultSdpSolver = "sdpa";
/// The solver Synthesize hands the same LMIs to when another stops without converging.
inline constexpr const char* kFallbackSdpSolver = "csdp";

}  // namespace riderless::gains
