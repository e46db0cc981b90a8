#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "riderless/model/lpv_model.h"

namespace riderless::model {
namespace {

TEST(PaperModelTest, CoefficientsAsPrinted) {
  const LpvModel p = PaperPrototype();
  EXPECT_EQ(p.name(), "paper");
  const double v = 2.0;
  const Matrix4 a = p.A(v);
  EXPECT_DOUBLE_EQ(a(0, 2), 1.0);
  EXPECT_DOUBLE_EQ(a(1, 3), 1.0);
  EXPECT_DOUBLE_EQ(a(2, 0), 13.67);
  EXPECT_DOUBLE_EQ(a(2, 1), 0.225 - 1.319 * v * v);
  EXPECT_DOUBLE_EQ(a(2, 2), -0.164 * v);
  EXPECT_DOUBLE_EQ(a(2, 3), -0.552 * v);
  EXPECT_DOUBLE_EQ(a(3, 0), 4.857);
  EXPECT_DOUBLE_EQ(a(3, 1), 10.81 - 1.125 * v * v);
  EXPECT_DOUBLE_EQ(a(3, 2), 3.621 * v);
  EXPECT_DOUBLE_EQ(a(3, 3), -2.388 * v);
  EXPECT_EQ(p.B(), Vector4(0, 0, -0.339, 7.457));
}

TEST(PaperModelTest, RollInputDerivedFromSymmetry) {
  const double a = PaperRollInputGain();
  EXPECT_NEAR(a, 0.708285 / 4.857, 1e-12);
  EXPECT_NEAR(a, 0.14583, 1e-5);
  const LpvModel p = PaperPrototype();
  EXPECT_EQ(p.E(), Vector4(0, 0, a, -0.339));

  const SecondOrderMatrices s = PaperPrototypeSecondOrder();
  // M symmetric positive definite.
  EXPECT_NEAR(s.M(0, 1), s.M(1, 0), 1e-12);
  Eigen::SelfAdjointEigenSolver<Matrix2> eig(s.M);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // K0 = -M A21 symmetric: this is what fixed a.
  EXPECT_NEAR(s.K0(0, 1), s.K0(1, 0), 1e-12 * s.K0.cwiseAbs().maxCoeff());
  // And the reconstruction reproduces the printed model.
  const LpvModel r = FromSecondOrder("paper", s.M, s.C1, s.K0, s.K2);
  EXPECT_TRUE(r.SameAs(p, 1e-12));
}

TEST(PaperModelTest, OnlyOneRollGainMakesK0Symmetric) {
  // Any other a gives an asymmetric K0: the derivation has a unique answer.
  const LpvModel p = PaperPrototype();
  for (double a : {0.10, 0.14, 0.15, 0.2}) {
    Matrix2 m_inv;
    m_inv << a, -0.339, -0.339, 7.457;
    const Matrix2 k0 = -m_inv.inverse() * p.A0().bottomLeftCorner<2, 2>();
    EXPECT_GT(std::abs(k0(0, 1) - k0(1, 0)), 1e-3) << "a = " << a;
  }
}

}  // namespace
}  // namespace riderless::model
