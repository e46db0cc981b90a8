// The rounding bounds of BoundedMatrix hold against a more precise reference (long double,
// 64-bit significand: its own error is 2048 times smaller), and MaxEigenvalueBound proves
// negative definiteness only of matrices that are negative definite, with a bound no lower
// than the true largest eigenvalue.

#include "bounded_matrix.h"

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

namespace riderless::gains::proof {
namespace {

using Eigen::MatrixXd;
using MatrixL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;

MatrixXd Random(int r, int c, std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  MatrixXd m(r, c);
  for (int i = 0; i < r; ++i) {
    for (int k = 0; k < c; ++k) m(i, k) = u(*rng);
  }
  return m;
}

TEST(BoundedMatrixTest, AnInputIsExact) {
  const BoundedMatrix m = BoundedMatrix::Exact(MatrixXd::Identity(3, 3) * 0.1);
  EXPECT_EQ(m.roundings(), 0);
  EXPECT_LE(m.FrobeniusErrorBound(), 1e-300);  // zero, rounded up
}

TEST(BoundedMatrixTest, TheErrorBoundCoversTheRoundingOfAChainOfProducts) {
  // W·(A·Y + B·K)·Wᵀ − Y·c, the shape of the proof's coefficients, with operands of very
  // different sizes so that cancellation happens.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const MatrixXd a = Random(4, 4, &rng, 20.0), y = Random(4, 4, &rng, 1e3),
                   b = Random(4, 1, &rng, 7.0), k = Random(1, 4, &rng, 500.0),
                   w = Random(4, 4, &rng, 0.1), c = Random(1, 1, &rng, 3.0);
    const BoundedMatrix A = BoundedMatrix::Exact(a), Y = BoundedMatrix::Exact(y),
                        B = BoundedMatrix::Exact(b), K = BoundedMatrix::Exact(k),
                        W = BoundedMatrix::Exact(w), C = BoundedMatrix::Exact(c);
    const BoundedMatrix f = W * (A * Y + B * K) * W.transpose() - Y.Times(C);
    const MatrixL al = a.cast<long double>(), yl = y.cast<long double>(), bl = b.cast<long double>(),
                  kl = k.cast<long double>(), wl = w.cast<long double>();
    const MatrixL exact = wl * (al * yl + bl * kl) * wl.transpose() - yl * static_cast<long double>(c(0, 0));
    const long double error = (f.value().cast<long double>() - exact).norm();
    EXPECT_LE(static_cast<double>(error), f.FrobeniusErrorBound()) << trial;
    EXPECT_GT(f.FrobeniusErrorBound(), 0.0);
    // Not absurdly loose either: within a few hundred times the actual error's scale.
    EXPECT_LT(f.FrobeniusErrorBound(), 1e-12 * f.magnitude().norm());
  }
}

TEST(BoundedMatrixTest, ProvesANegativeDefiniteMatrixWithABoundAboveItsLargestEigenvalue) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const MatrixXd q = Random(8, 8, &rng, 1.0);
    const MatrixXd s = -(q * q.transpose()) - 1e-3 * MatrixXd::Identity(8, 8);
    const BoundedMatrix m = BoundedMatrix::Exact(s).Symmetrized();
    const EigenvalueBound e = MaxEigenvalueBound(m);
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(s);
    ASSERT_TRUE(e.proved) << trial;
    EXPECT_GE(e.bound, es.eigenvalues()(7)) << trial;
    EXPECT_LT(e.bound, 0.0);
    EXPECT_LE(e.bound - es.eigenvalues()(7), 1e-5 * std::abs(es.eigenvalues()(7)) + 1e-12);
  }
}

TEST(BoundedMatrixTest, DoesNotProveAnIndefiniteOrSemidefiniteMatrix) {
  MatrixXd s = -MatrixXd::Identity(4, 4);
  s(2, 2) = 1e-9;  // one positive eigenvalue
  EXPECT_FALSE(MaxEigenvalueBound(BoundedMatrix::Exact(s)).proved);
  s(2, 2) = 0.0;  // semidefinite: no strict inequality to prove
  EXPECT_FALSE(MaxEigenvalueBound(BoundedMatrix::Exact(s)).proved);
}

TEST(BoundedMatrixTest, AMatrixNegativeOnlyByRoundingIsNotProved) {
  // (a + b) − a − c with a = 1, b = 2⁻⁵⁴, c = 2⁻⁵⁶ in the second diagonal entry: in double
  // a + b rounds to 1, so the computed entry is −2⁻⁵⁶ < 0 while the exact one is
  // 2⁻⁵⁴ − 2⁻⁵⁶ > 0. The computed matrix is negative definite, the exact one is not.
  auto diag = [](double x, double y) {
    MatrixXd m = MatrixXd::Zero(2, 2);
    m(0, 0) = x;
    m(1, 1) = y;
    return BoundedMatrix::Exact(m);
  };
  const BoundedMatrix a = diag(0.0, 1.0), b = diag(0.0, std::ldexp(1.0, -54));
  const BoundedMatrix m = ((a + b) - a - diag(1.0, std::ldexp(1.0, -56))).Symmetrized();
  ASSERT_LT(m.value()(1, 1), 0.0);
  const EigenvalueBound e = MaxEigenvalueBound(m);
  EXPECT_LT(e.estimate, 0.0);
  EXPECT_FALSE(e.proved);
  // With a margin far above the rounding it is proved, with a bound above the exact −1e-3.
  const BoundedMatrix n = ((a + b) - a - diag(1.0, 1e-3)).Symmetrized();
  const EigenvalueBound f = MaxEigenvalueBound(n);
  EXPECT_TRUE(f.proved);
  EXPECT_GE(f.bound, std::ldexp(1.0, -54) - 1e-3);
  EXPECT_LT(f.bound, 0.0);
}

TEST(BoundedMatrixTest, CholeskyFactorsAPositiveDefiniteMatrixAndRefusesOthers) {
  MatrixXd h(2, 2);
  h << 4, 2, 2, 3;
  MatrixXd r;
  ASSERT_TRUE(CholeskyFactor(h, &r));
  EXPECT_NEAR((r.transpose() * r - h).norm(), 0.0, 1e-15);
  h(1, 1) = 1.0;  // det < 0
  EXPECT_FALSE(CholeskyFactor(h, &r));
}

TEST(BoundedMatrixTest, RejectsShapesThatDoNotFit) {
  const BoundedMatrix a = BoundedMatrix::Exact(MatrixXd::Zero(2, 3));
  EXPECT_THROW(a * a, std::invalid_argument);
  EXPECT_THROW(a + a.transpose(), std::invalid_argument);
  EXPECT_THROW(a.Times(a), std::invalid_argument);
  EXPECT_THROW(MaxEigenvalueBound(BoundedMatrix::Exact(MatrixXd::Zero(2, 3))), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains::proof
