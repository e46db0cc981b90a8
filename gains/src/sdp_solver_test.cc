#include "riderless/gains/sdp_solver.h"

#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <gtest/gtest.h>

#include "riderless/gains/lmi_synthesis.h"
#include "sdpa_threads.h"

namespace riderless::gains {
namespace {

class SdpSolverTest : public ::testing::TestWithParam<std::string> {};

// minimise x1 + x2 s.t. [[x1, 1], [1, x2]] ⪰ 0, x1 − 0.5 ⪰ 0: optimum x1 = x2 = 1.
TEST_P(SdpSolverTest, SolvesASmallProblem) {
  SdpProblem p;
  const int x = p.AddVariables(2);
  const int fam = p.AddFamily("test");
  Eigen::MatrixXd e11 = Eigen::MatrixXd::Zero(2, 2), e22 = e11, ones = e11;
  e11(0, 0) = 1;
  e22(1, 1) = 1;
  ones(0, 1) = ones(1, 0) = 1;
  p.AddLmi(AffineMatrix::Variable(x, e11) + AffineMatrix::Variable(x + 1, e22) +
               AffineMatrix::Constant(ones),
           +1, fam);
  p.AddLmi(AffineMatrix::Variable(x, Eigen::MatrixXd::Ones(1, 1)) -
               AffineMatrix::Constant(0.5 * Eigen::MatrixXd::Ones(1, 1)),
           +1, fam);
  p.SetObjective(x, 1.0);
  p.SetObjective(x + 1, 1.0);
  const SdpSolution s = MakeSdpSolver(GetParam())->Solve(p, {});
  ASSERT_TRUE(s.status == SdpStatus::kOptimal || s.status == SdpStatus::kFeasible)
      << s.native_status;
  EXPECT_NEAR(s.x[0], 1.0, 1e-4);
  EXPECT_NEAR(s.x[1], 1.0, 1e-4);
  EXPECT_NEAR(s.x[0] + s.x[1], 2.0, 1e-4);
  EXPECT_GT(s.iterations, 0);
}

// x ⪰ 1 and x ⪯ −1: no solution.
TEST_P(SdpSolverTest, DetectsInfeasibility) {
  SdpProblem p;
  const int x = p.AddVariables(1);
  const int fam = p.AddFamily("test");
  const Eigen::MatrixXd one = Eigen::MatrixXd::Ones(1, 1);
  p.AddLmi(AffineMatrix::Variable(x, one) - AffineMatrix::Constant(one), +1, fam);
  p.AddLmi(AffineMatrix::Variable(x, one) + AffineMatrix::Constant(one), -1, fam);
  p.SetObjective(x, 1.0);
  const SdpSolution s = MakeSdpSolver(GetParam())->Solve(p, {});
  EXPECT_EQ(s.status, SdpStatus::kInfeasible) << s.native_status;
}

INSTANTIATE_TEST_SUITE_P(AllSolvers, SdpSolverTest, ::testing::Values("csdp", "sdpa", "dsdp"));

TEST(SdpSolverFactoryTest, RejectsUnknownNames) {
  try {
    MakeSdpSolver("mosek");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("csdp, sdpa, dsdp"), std::string::npos);
  }
  EXPECT_EQ(SdpSolverNames().front(), kDefaultSdpSolver);
  EXPECT_EQ(SdpSolverNames().size(), 3u);
}

TEST(SdpProblemTest, WritesSdpaSparse) {
  SdpProblem p;
  const int x = p.AddVariables(1);
  const int fam = p.AddFamily("test");
  p.AddLmi(AffineMatrix::Variable(x, Eigen::MatrixXd::Identity(2, 2)) -
               AffineMatrix::Constant(Eigen::MatrixXd::Identity(2, 2)),
           +1, fam);
  p.SetObjective(x, 3.0);
  std::ostringstream os;
  p.WriteSdpaSparse(os);
  EXPECT_NE(os.str().find("1 = m\n1 = nBlocks\n2\n3\n"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("0 1 1 1 1\n"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("1 1 2 2 1\n"), std::string::npos) << os.str();
}

// The three solvers agree on the gain design itself.
TEST(SdpSolverAgreementTest, SolversAgreeOnASmallDesign) {
  SynthesisOptions o;
  o.v_min = 1.5;
  o.v_max = 2.5;
  o.grid_intervals = 5;
  std::vector<double> speeds;
  for (int j = 0; j <= 5; ++j) speeds.push_back(1.5 + 0.2 * j);
  const LmiProblem p = BuildLmiProblem(model::PaperPrototype(), speeds, o);
  std::vector<std::vector<RowVector4>> k;
  std::vector<double> objective;
  for (const std::string name : {"csdp", "sdpa", "dsdp"}) {
    const SdpSolution s = MakeSdpSolver(name)->Solve(p.sdp, {});
    ASSERT_TRUE(s.status == SdpStatus::kOptimal || s.status == SdpStatus::kFeasible)
        << name << ": " << s.native_status;
    const auto mins = p.sdp.BlockMinEigenvalues(s.x);
    EXPECT_GT(*std::min_element(mins.begin(), mins.end()), -0.5 * o.margin) << name;
    std::vector<Matrix4> y;
    std::vector<RowVector4> kbar;
    ExtractSolution(p, s.x, &y, &kbar);
    k.emplace_back();
    for (size_t j = 0; j < y.size(); ++j) k.back().push_back(y[j].llt().solve(kbar[j].transpose()).transpose());
    double obj = 0.0;
    for (int i = 0; i < p.sdp.num_variables(); ++i) obj += p.sdp.objective()[i] * s.x[i];
    objective.push_back(obj);
  }
  // Objectives to 1e-5 relative (the solvers' gap tolerances are ~1e-7); gains to 1e-2
  // relative: the optimum is flat in some directions of (Y, K̄), and K = K̄·Y⁻¹ amplifies
  // the solvers' differences by cond(Y).
  for (int s = 1; s < 3; ++s) {
    EXPECT_NEAR(objective[s], objective[0], 1e-5 * std::abs(objective[0])) << s;
    for (size_t j = 0; j < k[0].size(); ++j) {
      EXPECT_LT((k[s][j] - k[0][j]).cwiseAbs().maxCoeff(), 1e-2 * k[0][j].cwiseAbs().maxCoeff())
          << "solver " << s << " speed " << speeds[j] << ": " << k[s][j] << " vs " << k[0][j];
    }
  }
}

// SDPA's per-block Schur-complement threads run in the caller (sdpa_threads.h): the link
// carries the wrap, and the answer is the one SDPA gives with its own threads (the shipped
// schedule's regeneration test compares it to the schedule made with them, to 1e-4).
TEST(SdpaSolverTest, RunsItsSchurComplementThreadsInTheCaller) {
  SynthesisOptions o;
  std::vector<double> speeds;
  for (int j = 0; j <= 5; ++j) speeds.push_back(1.5 + 0.2 * j);
  const LmiProblem p = BuildLmiProblem(model::PaperPrototype(), speeds, o);
  const long before = internal::InlineSdpaThreads::inlined();
  const SdpSolution s = MakeSdpSolver("sdpa")->Solve(p.sdp, {});
  ASSERT_TRUE(s.status == SdpStatus::kOptimal || s.status == SdpStatus::kFeasible);
  EXPECT_GE(internal::InlineSdpaThreads::inlined() - before, s.iterations);
  EXPECT_GT(s.iterate.wall_s, 0.0);
  EXPECT_GT(s.setup.wall_s, 0.0);
}

}  // namespace
}  // namespace riderless::gains
