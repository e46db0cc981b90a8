// CSDP 6.2 backend (libsdp-dev), fed through easy_sdp() with its native block structures.
// CSDP solves   max tr(C·X)  s.t. tr(Aᵢ·X) = aᵢ, X ⪰ 0   and its dual
//               min aᵀy      s.t. Σ yᵢAᵢ − C = Z ⪰ 0,
// so our problem (min cᵀx, Σ xᵢFᵢ − F₀ ⪰ 0) is CSDP's dual with y = x, Aᵢ = Fᵢ, C = F₀,
// a = c. CSDP forms the m×m Schur complement densely and factors it with LAPACK.

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <vector>

extern "C" {
#include <csdp/declarations.h>
}

#include "riderless/gains/sdp_solver.h"
#include "stdout_capture.h"

namespace riderless::gains {
namespace {

// CSDP's matrices are 1-based and column-major: ijtok(i, j, lda) = (j − 1)·lda + i − 1.
inline int Ijtok(int i, int j, int lda) { return (j - 1) * lda + i - 1; }

template <typename T>
T* Alloc(size_t count) {
  void* p = std::calloc(count, sizeof(T));
  if (p == nullptr) throw std::bad_alloc();
  return static_cast<T*>(p);
}

class CsdpSolver final : public SdpSolver {
 public:
  std::string name() const override { return "csdp"; }

  SdpSolution Solve(const SdpProblem& problem, const SdpSolverOptions& options) const override {
    const auto start = std::chrono::steady_clock::now();
    const Stopwatch setup_time;
    const int k = problem.num_variables();
    const int nblocks = problem.num_blocks();
    const auto& sizes = problem.block_sizes();
    int n = 0;
    for (int s : sizes) n += s;

    // C = F₀, dense per block.
    blockmatrix C;
    C.nblocks = nblocks;
    C.blocks = Alloc<blockrec>(nblocks + 1);
    for (int b = 1; b <= nblocks; ++b) {
      C.blocks[b].blockcategory = MATRIX;
      C.blocks[b].blocksize = sizes[b - 1];
      C.blocks[b].data.mat = Alloc<double>(static_cast<size_t>(sizes[b - 1]) * sizes[b - 1]);
    }
    double* a = Alloc<double>(k + 1);
    for (int i = 1; i <= k; ++i) a[i] = problem.objective()[i - 1];

    // Constraint i: a linked list of sparse blocks, in increasing block order.
    constraintmatrix* constraints = Alloc<constraintmatrix>(k + 1);
    const auto& entries = problem.entries();
    size_t e = 0;
    while (e < entries.size() && entries[e].var == 0) {
      const SdpEntry& x = entries[e++];
      double* m = C.blocks[x.block + 1].data.mat;
      const int lda = sizes[x.block];
      m[Ijtok(x.row + 1, x.col + 1, lda)] = x.value;
      m[Ijtok(x.col + 1, x.row + 1, lda)] = x.value;
    }
    std::vector<sparseblock*> tails(k + 1, nullptr);
    while (e < entries.size()) {
      const int var = entries[e].var;
      const int block = entries[e].block;
      size_t end = e;
      while (end < entries.size() && entries[end].var == var && entries[end].block == block) ++end;
      const int count = static_cast<int>(end - e);
      sparseblock* sb = Alloc<sparseblock>(1);
      sb->next = nullptr;
      sb->nextbyblock = nullptr;
      sb->entries = Alloc<double>(count + 1);
      sb->iindices = Alloc<int>(count + 1);
      sb->jindices = Alloc<int>(count + 1);
      sb->numentries = count;
      sb->blocknum = block + 1;
      sb->blocksize = sizes[block];
      sb->constraintnum = var;
      sb->issparse = 1;
      for (int t = 1; t <= count; ++t, ++e) {
        sb->iindices[t] = entries[e].row + 1;
        sb->jindices[t] = entries[e].col + 1;
        sb->entries[t] = entries[e].value;
      }
      if (tails[var] == nullptr) {
        constraints[var].blocks = sb;
      } else {
        tails[var]->next = sb;
      }
      tails[var] = sb;
    }

    blockmatrix X, Z;
    double* y = nullptr;
    double pobj = 0.0, dobj = 0.0;
    int ret;
    std::string log;
    const StepTime setup = setup_time.Elapsed();
    const Stopwatch iterate;
    {
      internal::StdoutCapture capture(options.verbose);
      // easy_sdp starts from the point it is given; initsoln makes CSDP's default one.
      initsoln(n, k, C, a, constraints, &X, &y, &Z);
      ret = easy_sdp(n, k, C, a, constraints, 0.0, &X, &y, &Z, &pobj, &dobj);
      log = capture.Finish();
    }
    const StepTime iterated = iterate.Elapsed();

    SdpSolution s;
    s.setup = setup;
    s.iterate = iterated;
    s.x.assign(y + 1, y + 1 + k);
    s.primal_objective = dobj;  // aᵀy: our objective
    s.dual_objective = pobj;
    s.iterations = internal::CountLinesStartingWith(log, "Iter:");
    std::ostringstream native;
    native << "easy_sdp returned " << ret;
    s.native_status = native.str();
    switch (ret) {
      case 0: s.status = SdpStatus::kOptimal; break;
      case 1: s.status = SdpStatus::kUnbounded; break;   // CSDP primal infeasible
      case 2: s.status = SdpStatus::kInfeasible; break;  // CSDP dual infeasible: our LMIs
      case 3: s.status = SdpStatus::kFeasible; break;    // "partial success": reduced accuracy
      default: s.status = SdpStatus::kNotConverged; break;
    }
    free_prob(n, k, C, a, constraints, X, y, Z);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return s;
  }
};

}  // namespace

std::unique_ptr<SdpSolver> MakeCsdpSolver() { return std::make_unique<CsdpSolver>(); }

}  // namespace riderless::gains
