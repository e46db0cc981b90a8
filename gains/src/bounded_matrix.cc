#include "bounded_matrix.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

namespace riderless::gains::proof {
namespace {

constexpr double kUnitRoundoff = 0x1p-53;

// Rounds a non-negative bound computed in floating point up past its own few roundings
// (a sum of a handful of non-negative terms: relative error far below 1e-12).
double Up(double x) { return x * (1.0 + 1e-12) + std::numeric_limits<double>::denorm_min(); }

void RequireSameShape(const BoundedMatrix& a, const BoundedMatrix& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    throw std::invalid_argument("BoundedMatrix: shapes differ");
  }
}

}  // namespace

double Gamma(int n) {
  const double nu = n * kUnitRoundoff;
  return nu / (1.0 - nu);
}

BoundedMatrix::BoundedMatrix(Eigen::MatrixXd value, Eigen::MatrixXd magnitude, int roundings)
    : value_(std::move(value)), magnitude_(std::move(magnitude)), roundings_(roundings) {}

BoundedMatrix BoundedMatrix::Exact(const Eigen::MatrixXd& m) {
  return BoundedMatrix(m, m.cwiseAbs(), 0);
}

BoundedMatrix BoundedMatrix::Scalar(double x) {
  return Exact(Eigen::MatrixXd::Constant(1, 1, x));
}

BoundedMatrix BoundedMatrix::operator+(const BoundedMatrix& o) const {
  RequireSameShape(*this, o);
  return BoundedMatrix(value_ + o.value_, magnitude_ + o.magnitude_,
                       std::max(roundings_, o.roundings_) + 1);
}

BoundedMatrix BoundedMatrix::operator-(const BoundedMatrix& o) const {
  RequireSameShape(*this, o);
  return BoundedMatrix(value_ - o.value_, magnitude_ + o.magnitude_,
                       std::max(roundings_, o.roundings_) + 1);
}

BoundedMatrix BoundedMatrix::operator-() const { return BoundedMatrix(-value_, magnitude_, roundings_); }

BoundedMatrix BoundedMatrix::operator*(const BoundedMatrix& o) const {
  if (cols() != o.rows()) throw std::invalid_argument("BoundedMatrix: product shapes differ");
  // A term of an entry: one of ours times one of the other's (their roundings add), one
  // multiplication, then at most k − 1 additions in whatever order the product sums, and
  // one more for a blocked product's accumulation.
  return BoundedMatrix(value_ * o.value_, magnitude_ * o.magnitude_,
                       roundings_ + o.roundings_ + cols() + 1);
}

BoundedMatrix BoundedMatrix::Times(const BoundedMatrix& s) const {
  if (s.rows() != 1 || s.cols() != 1) throw std::invalid_argument("BoundedMatrix: not a scalar");
  return BoundedMatrix(value_ * s.value_(0, 0), magnitude_ * s.magnitude_(0, 0),
                       roundings_ + s.roundings_ + 1);
}

BoundedMatrix BoundedMatrix::transpose() const {
  return BoundedMatrix(value_.transpose(), magnitude_.transpose(), roundings_);
}

BoundedMatrix BoundedMatrix::Symmetrized() const {
  if (rows() != cols()) throw std::invalid_argument("BoundedMatrix: not square");
  // fl(x_ij + x_ji) = fl(x_ji + x_ij) and the halving is exact: the result is exactly
  // symmetric. Its exact value is the exact matrix's own (it is symmetric).
  return BoundedMatrix(0.5 * (value_ + value_.transpose()),
                       0.5 * (magnitude_ + magnitude_.transpose()), roundings_ + 1);
}

BoundedMatrix BoundedMatrix::Blocks(const BoundedMatrix& a, const BoundedMatrix& b,
                                    const BoundedMatrix& c, const BoundedMatrix& d) {
  if (a.rows() != b.rows() || c.rows() != d.rows() || a.cols() != c.cols() ||
      b.cols() != d.cols()) {
    throw std::invalid_argument("BoundedMatrix: block shapes differ");
  }
  const int r = a.rows() + c.rows(), k = a.cols() + b.cols();
  Eigen::MatrixXd v(r, k), m(r, k);
  v << a.value_, b.value_, c.value_, d.value_;
  m << a.magnitude_, b.magnitude_, c.magnitude_, d.magnitude_;
  return BoundedMatrix(std::move(v), std::move(m),
                       std::max({a.roundings_, b.roundings_, c.roundings_, d.roundings_}));
}

double BoundedMatrix::FrobeniusErrorBound() const {
  // |computed − exact| ≤ γ_N·Σ|term|, and Σ|term| ≤ magnitude/(1 − γ_N) (the magnitude is
  // computed through the same N roundings, from non-negative numbers).
  const double g = Gamma(roundings_);
  return Up(g / (1.0 - g) * Up(magnitude_.norm()));
}

bool CholeskyFactor(const Eigen::MatrixXd& h, Eigen::MatrixXd* r) {
  const int n = static_cast<int>(h.rows());
  *r = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    double d = h(j, j);
    for (int k = 0; k < j; ++k) d -= (*r)(k, j) * (*r)(k, j);
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    (*r)(j, j) = std::sqrt(d);
    for (int i = j + 1; i < n; ++i) {
      double s = h(j, i);
      for (int k = 0; k < j; ++k) s -= (*r)(k, j) * (*r)(k, i);
      (*r)(j, i) = s / (*r)(j, j);
      if (!std::isfinite((*r)(j, i))) return false;
    }
  }
  return true;
}

EigenvalueBound MaxEigenvalueBound(const BoundedMatrix& m) {
  const Eigen::MatrixXd& s = m.value();
  if (s.rows() != s.cols() || s != s.transpose()) {
    throw std::invalid_argument("MaxEigenvalueBound: the computed matrix is not exactly symmetric");
  }
  EigenvalueBound out;
  if (!s.allFinite()) {
    out.estimate = std::numeric_limits<double>::infinity();
    return out;
  }
  const int n = static_cast<int>(s.rows());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(s, Eigen::EigenvaluesOnly);
  out.estimate = es.eigenvalues()(n - 1);
  if (!(out.estimate < 0.0)) return out;
  const double error = m.FrobeniusErrorBound();
  // The eigensolver only proposes where to shift; the Cholesky factorisation proves it. The
  // smallest slack that factors gives the tightest bound.
  for (double slack : {1e-6, 1e-4, 1e-2, 0.1, 0.5}) {
    const double b = out.estimate * (1.0 - slack);  // b < 0, above the estimate
    Eigen::MatrixXd h = -s;
    double max_diag = 0.0;
    for (int i = 0; i < n; ++i) {
      h(i, i) = b - s(i, i);
      max_diag = std::max(max_diag, std::abs(h(i, i)));
    }
    Eigen::MatrixXd r;
    if (!CholeskyFactor(h, &r)) continue;
    const double delta = Up(Gamma(n + 1) * Up(r.squaredNorm())) + error +
                         Up(kUnitRoundoff / (1.0 - kUnitRoundoff) * max_diag);
    // b + δ rounded upward (its one rounding, whatever its sign).
    out.bound = b + delta + std::abs(b + delta) * 4 * kUnitRoundoff +
                std::numeric_limits<double>::denorm_min();
    out.proved = out.bound < 0.0;
    return out;
  }
  return out;
}

}  // namespace riderless::gains::proof
