#include "riderless/model/lpv_model.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace riderless::model {
namespace {

TEST(LpvModelTest, RejectsNonFiniteEntriesNamingThem) {
  Matrix4 a = Matrix4::Zero();
  a(2, 1) = std::numeric_limits<double>::quiet_NaN();
  try {
    LpvModel("m", Matrix4::Zero(), a, Matrix4::Zero(), Vector4::Zero(), Vector4::Zero());
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("A1(2,1)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'m'"), std::string::npos) << e.what();
  }
  Vector4 e = Vector4::Zero();
  e(3) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(LpvModel("m", Matrix4::Zero(), Matrix4::Zero(), Matrix4::Zero(),
                        Vector4::Zero(), e),
               std::invalid_argument);
}

TEST(LpvModelTest, AIsQuadraticInSpeed) {
  const Matrix4 a0 = Matrix4::Random(), a1 = Matrix4::Random(), a2 = Matrix4::Random();
  const LpvModel m("m", a0, a1, a2, Vector4::Random(), Vector4::Random());
  EXPECT_TRUE(m.A(2.5).isApprox(a0 + 2.5 * a1 + 6.25 * a2));
}

TEST(LpvModelTest, SameAsComparesNameAndCoefficients) {
  const LpvModel p = PaperPrototype();
  EXPECT_TRUE(p.SameAs(PaperPrototype()));
  Matrix4 a0 = p.A0();
  a0(2, 0) += 1e-6;
  const LpvModel q("paper", a0, p.A1(), p.A2(), p.B(), p.E());
  EXPECT_FALSE(p.SameAs(q));
  EXPECT_TRUE(p.SameAs(q, 1e-5));
  const LpvModel r("other", p.A0(), p.A1(), p.A2(), p.B(), p.E());
  EXPECT_FALSE(p.SameAs(r, 1.0));
}

TEST(LpvModelTest, FromSecondOrderBuildsTheBlocks) {
  Matrix2 m, c1, k0, k2;
  m << 2.0, 0.5, 0.5, 1.0;
  c1 << 0.0, 3.0, -1.0, 2.0;
  k0 << -10.0, -2.0, -2.0, -1.0;
  k2 << 0.0, 7.0, 0.0, 2.0;
  const LpvModel model = FromSecondOrder("x", m, c1, k0, k2);
  const Matrix2 mi = m.inverse();
  const Matrix2 i2 = model.A0().topRightCorner(2, 2);
  EXPECT_TRUE(i2.isIdentity());
  EXPECT_TRUE(model.A0().topLeftCorner(2, 2).isZero());
  EXPECT_TRUE(model.A0().bottomRightCorner(2, 2).isZero());
  EXPECT_TRUE(model.A0().bottomLeftCorner(2, 2).isApprox(-mi * k0));
  EXPECT_TRUE(model.A1().bottomRightCorner(2, 2).isApprox(-mi * c1));
  EXPECT_TRUE(model.A2().bottomLeftCorner(2, 2).isApprox(-mi * k2));
  EXPECT_DOUBLE_EQ(model.A1().topRows(2).cwiseAbs().sum() +
                       model.A1().bottomLeftCorner(2, 2).cwiseAbs().sum(), 0.0);
  EXPECT_TRUE(model.B().tail<2>().isApprox(mi.col(1)));
  EXPECT_TRUE(model.E().tail<2>().isApprox(mi.col(0)));
  EXPECT_TRUE(model.B().head<2>().isZero());
  EXPECT_TRUE(model.E().head<2>().isZero());
}

TEST(LpvModelTest, FromSecondOrderRejectsBadMassMatrix) {
  Matrix2 z = Matrix2::Zero();
  Matrix2 asym;
  asym << 1.0, 0.2, 0.3, 1.0;
  EXPECT_THROW(FromSecondOrder("x", asym, z, z, z), std::invalid_argument);
  Matrix2 indefinite;
  indefinite << 1.0, 2.0, 2.0, 1.0;
  try {
    FromSecondOrder("x", indefinite, z, z, z);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos);
  }
}

}  // namespace
}  // namespace riderless::model
