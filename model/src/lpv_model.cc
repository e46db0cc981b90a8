#include "riderless/model/lpv_model.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace riderless::model {
namespace {

template <typename Derived>
void ThrowUnlessFinite(const std::string& model, const char* what,
                       const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      if (!std::isfinite(m(i, j))) {
        std::ostringstream os;
        os << "LpvModel '" << model << "': " << what << "(" << i << "," << j << ") is "
           << m(i, j) << "; expected a finite number";
        throw std::invalid_argument(os.str());
      }
    }
  }
}

}  // namespace

LpvModel::LpvModel(std::string name, Matrix4 a0, Matrix4 a1, Matrix4 a2, Vector4 b,
                   Vector4 e, std::string source)
    : name_(std::move(name)),
      source_(std::move(source)),
      a0_(a0),
      a1_(a1),
      a2_(a2),
      b_(b),
      e_(e) {
  ThrowUnlessFinite(name_, "A0", a0_);
  ThrowUnlessFinite(name_, "A1", a1_);
  ThrowUnlessFinite(name_, "A2", a2_);
  ThrowUnlessFinite(name_, "B", b_);
  ThrowUnlessFinite(name_, "E", e_);
}

bool LpvModel::SameAs(const LpvModel& other, double tol) const {
  auto close = [tol](const auto& x, const auto& y) {
    return ((x - y).cwiseAbs().array() <= tol).all();
  };
  return name_ == other.name_ && close(a0_, other.a0_) && close(a1_, other.a1_) &&
         close(a2_, other.a2_) && close(b_, other.b_) && close(e_, other.e_);
}

LpvModel FromSecondOrder(std::string name, const Matrix2& M, const Matrix2& C1,
                         const Matrix2& K0, const Matrix2& K2, std::string source) {
  ThrowUnlessFinite(name, "M", M);
  ThrowUnlessFinite(name, "C1", C1);
  ThrowUnlessFinite(name, "K0", K0);
  ThrowUnlessFinite(name, "K2", K2);
  const double asym = std::abs(M(0, 1) - M(1, 0));
  if (asym > 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff())) {
    std::ostringstream os;
    os << "FromSecondOrder '" << name << "': M is not symmetric (M(0,1) = " << M(0, 1)
       << ", M(1,0) = " << M(1, 0) << "); expected a symmetric positive definite mass matrix";
    throw std::invalid_argument(os.str());
  }
  Eigen::LLT<Matrix2> llt(M);
  if (llt.info() != Eigen::Success || M(0, 0) <= 0 || M.determinant() <= 0) {
    std::ostringstream os;
    os << "FromSecondOrder '" << name << "': M = [[" << M(0, 0) << ", " << M(0, 1) << "], ["
       << M(1, 0) << ", " << M(1, 1)
       << "]] is not positive definite; expected a symmetric positive definite mass matrix";
    throw std::invalid_argument(os.str());
  }
  const Matrix2 m_inv = llt.solve(Matrix2::Identity());

  Matrix4 a0 = Matrix4::Zero();
  Matrix4 a1 = Matrix4::Zero();
  Matrix4 a2 = Matrix4::Zero();
  a0.topRightCorner<2, 2>() = Matrix2::Identity();
  a0.bottomLeftCorner<2, 2>() = -m_inv * K0;
  a1.bottomRightCorner<2, 2>() = -m_inv * C1;
  a2.bottomLeftCorner<2, 2>() = -m_inv * K2;
  Vector4 b = Vector4::Zero();
  Vector4 e = Vector4::Zero();
  b.tail<2>() = m_inv.col(1);
  e.tail<2>() = m_inv.col(0);
  return LpvModel(std::move(name), a0, a1, a2, b, e, std::move(source));
}

}  // namespace riderless::model
