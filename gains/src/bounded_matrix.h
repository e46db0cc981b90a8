#pragma once

// Private to the gains library: floating-point matrices that carry a bound on their own
// rounding error, and a sound upper bound on the largest eigenvalue of the exact matrix.
// The segment proof (segment_proof.cc) computes Bernstein coefficient matrices with these,
// so that "negative definite" is a statement about the exact coefficients of the file's
// numbers, not about what double arithmetic happened to produce.
//
// The error bound (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., §3.1,
// Lemma 3.1): every quantity here is a sum of products of exact inputs (doubles taken as
// the real numbers they are). Evaluated in IEEE double arithmetic with round-to-nearest,
// each product term of the exact expansion reaches the result multiplied by at most N
// factors (1 + δ), |δ| ≤ u = 2⁻⁵³, where N counts the roundings on the term's way (one per
// multiplication, one per addition it passes; a fused multiply-add rounds less). So
//     |computed − exact| ≤ γ_N · Σ |term|,   γ_N = N·u / (1 − N·u),
// entrywise. A BoundedMatrix keeps the computed value, the same expression evaluated on
// the inputs' magnitudes (Σ|term|, itself computed to within a factor 1 ± γ_N), and N.
// No division and no square root is ever applied to a BoundedMatrix: they would not keep
// the "sum of products of inputs" form this bound rests on.

#include <Eigen/Core>

namespace riderless::gains::proof {

class BoundedMatrix {
 public:
  /// An input: the double matrix `m`, exactly (no rounding error).
  static BoundedMatrix Exact(const Eigen::MatrixXd& m);
  /// A 1×1 input.
  static BoundedMatrix Scalar(double x);

  const Eigen::MatrixXd& value() const { return value_; }
  /// Σ |term| of the exact expansion, entrywise (as computed: within 1 ± γ_N).
  const Eigen::MatrixXd& magnitude() const { return magnitude_; }
  /// N: the most roundings any term of the expansion has been through.
  int roundings() const { return roundings_; }
  int rows() const { return static_cast<int>(value_.rows()); }
  int cols() const { return static_cast<int>(value_.cols()); }

  BoundedMatrix operator+(const BoundedMatrix& other) const;
  BoundedMatrix operator-(const BoundedMatrix& other) const;
  BoundedMatrix operator-() const;  ///< exact
  /// The matrix product (inner dimension k: one multiplication and at most k − 1 additions
  /// per term, plus one for an accumulation into zero that a blocked product may do).
  BoundedMatrix operator*(const BoundedMatrix& other) const;
  /// This matrix times the 1×1 `scalar`.
  BoundedMatrix Times(const BoundedMatrix& scalar) const;
  BoundedMatrix transpose() const;  ///< exact
  /// (X + Xᵀ)/2: exactly symmetric, for a matrix whose exact value is symmetric.
  BoundedMatrix Symmetrized() const;
  /// [[a, b], [c, d]] (exact).
  static BoundedMatrix Blocks(const BoundedMatrix& a, const BoundedMatrix& b,
                              const BoundedMatrix& c, const BoundedMatrix& d);

  /// ‖exact − value()‖_F ≤ this (rounded up).
  double FrobeniusErrorBound() const;

 private:
  BoundedMatrix(Eigen::MatrixXd value, Eigen::MatrixXd magnitude, int roundings);
  Eigen::MatrixXd value_, magnitude_;
  int roundings_ = 0;
};

/// γ_n = n·u/(1 − n·u), u = 2⁻⁵³ (the unit roundoff of IEEE double, round-to-nearest).
double Gamma(int n);

/// What MaxEigenvalueBound found.
struct EigenvalueBound {
  /// `bound` is proved: λ_max(exact) ≤ bound. False when no bound was proved (the matrix's
  /// computed λ_max is ≥ 0, or the Cholesky certificate failed at every shift).
  bool proved = false;
  double bound = 0.0;     ///< proved upper bound on λ_max of the exact matrix
  double estimate = 0.0;  ///< λ_max of the computed matrix (LAPACK-style eigensolver)
};

/// A proved upper bound on the largest eigenvalue of the exact symmetric matrix that `m`
/// bounds (m.value() must be exactly symmetric: use Symmetrized()). Sought only when the
/// estimate is negative (the question here is always "negative definite?").
///
/// How, independently of the eigensolver (which only proposes a shift): with S = m.value()
/// and b = λ̂ + a slack, a floating-point Cholesky factorisation of H = fl(b·I − S) that runs
/// to completion gives H + ΔH = R̂ᵀR̂ ⪰ 0 with |ΔH| ≤ γ_{n+1}|R̂ᵀ||R̂| (Higham, Thm 10.3),
/// so λ_min(H) ≥ −γ_{n+1}‖R̂‖_F². With ‖S − exact‖₂ ≤ FrobeniusErrorBound() and the rounding
/// of H's diagonal, λ_max(exact) ≤ b + γ_{n+1}‖R̂‖_F² + ‖S − exact‖_F + u·max|H_ii|.
EigenvalueBound MaxEigenvalueBound(const BoundedMatrix& m);

/// The floating-point Cholesky factor R (upper triangular, H = RᵀR) of the symmetric `h`,
/// by the textbook inner-product algorithm Higham's Theorem 10.3 is about; false if a
/// pivot is not positive (or not finite).
bool CholeskyFactor(const Eigen::MatrixXd& h, Eigen::MatrixXd* r);

}  // namespace riderless::gains::proof
