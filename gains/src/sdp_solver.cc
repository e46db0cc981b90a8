#include "riderless/gains/sdp_solver.h"

#include <sstream>
#include <stdexcept>

namespace riderless::gains {

std::unique_ptr<SdpSolver> MakeCsdpSolver();
std::unique_ptr<SdpSolver> MakeSdpaSolver();
std::unique_ptr<SdpSolver> MakeDsdpSolver();

const char* ToString(SdpStatus status) {
  switch (status) {
    case SdpStatus::kOptimal: return "optimal";
    case SdpStatus::kFeasible: return "feasible";
    case SdpStatus::kInfeasible: return "infeasible";
    case SdpStatus::kUnbounded: return "unbounded";
    case SdpStatus::kNotConverged: return "not-converged";
  }
  return "unknown";
}

std::vector<std::string> SdpSolverNames() {
  std::vector<std::string> names{kDefaultSdpSolver};
  for (const char* n : {"csdp", "sdpa", "dsdp"}) {
    if (names.front() != n) names.push_back(n);
  }
  return names;
}

std::unique_ptr<SdpSolver> MakeSdpSolver(std::string_view name) {
  if (name == "csdp") return MakeCsdpSolver();
  if (name == "sdpa") return MakeSdpaSolver();
  if (name == "dsdp") return MakeDsdpSolver();
  std::ostringstream os;
  os << "unknown SDP solver '" << name << "'; expected one of csdp, sdpa, dsdp";
  throw std::invalid_argument(os.str());
}

}  // namespace riderless::gains
