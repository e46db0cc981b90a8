#pragma once

/// @file
/// A block-diagonal semidefinite program in the one form the three Debian solvers share,
/// and a small affine-matrix algebra to write LMIs in it. Not for the real-time path.
///
/// The form is SDPA's primal (and CSDP's and DSDP's dual):
///
///     minimise  cᵀx   subject to   F(x) = x₁F₁ + … + x_mF_m − F₀ ⪰ 0,
///
/// with every Fᵢ symmetric and block diagonal. Variables are numbered 1..m (index 0 names the
/// constant F₀, as in the SDPA sparse file format); blocks 0..n_b−1; entries are stored for
/// the upper triangle (row ≤ col), 0-based within a block.

#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace riderless::gains {

/// One stored coefficient: F_var(block)[row, col] = value (row ≤ col).
struct SdpEntry {
  int var;
  int block;
  int row;
  int col;
  double value;
};

/// A matrix whose entries are affine in the SDP variables: M(x) = M₀ + Σ xᵢ Mᵢ.
class AffineMatrix {
 public:
  AffineMatrix(int rows, int cols);
  /// The constant matrix m.
  static AffineMatrix Constant(const Eigen::MatrixXd& m);
  /// The matrix that is `coefficient` times variable `var`.
  static AffineMatrix Variable(int var, const Eigen::MatrixXd& coefficient);

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  const Eigen::MatrixXd& constant() const { return constant_; }
  const std::map<int, Eigen::MatrixXd>& terms() const { return terms_; }

  AffineMatrix operator+(const AffineMatrix& other) const;
  AffineMatrix operator-(const AffineMatrix& other) const;
  AffineMatrix operator*(double s) const;
  AffineMatrix transpose() const;
  /// Constant matrix times affine matrix, and affine matrix times constant matrix.
  friend AffineMatrix operator*(const Eigen::MatrixXd& left, const AffineMatrix& right);
  AffineMatrix operator*(const Eigen::MatrixXd& right) const;
  /// [[a, b], [c, d]].
  static AffineMatrix Blocks(const AffineMatrix& a, const AffineMatrix& b, const AffineMatrix& c,
                             const AffineMatrix& d);
  /// The value at x (x[i-1] is variable i).
  Eigen::MatrixXd Evaluate(const std::vector<double>& x) const;

 private:
  int rows_, cols_;
  Eigen::MatrixXd constant_;
  std::map<int, Eigen::MatrixXd> terms_;
};

class SdpProblem {
 public:
  /// Adds `count` variables and returns the index of the first (1-based).
  int AddVariables(int count);
  int num_variables() const { return num_variables_; }

  /// Names a constraint family (e.g. "rate (8)") and returns its tag for AddLmi.
  int AddFamily(std::string name);
  const std::vector<std::string>& family_names() const { return family_names_; }

  /// Adds the constraint M(x) ⪰ 0 (if `sense` > 0) or M(x) ⪯ 0 (if `sense` < 0) as one block.
  /// M must be square; it is symmetrised ((M + Mᵀ)/2). Returns the block index.
  int AddLmi(const AffineMatrix& m, int sense, int family);

  /// c_var, the objective coefficient of variable `var` (minimised).
  void SetObjective(int var, double c);
  const std::vector<double>& objective() const { return c_; }

  int num_blocks() const { return static_cast<int>(block_sizes_.size()); }
  const std::vector<int>& block_sizes() const { return block_sizes_; }
  const std::vector<int>& block_families() const { return block_families_; }
  /// Entries sorted by (var, block, row, col), duplicates merged, zeros dropped.
  const std::vector<SdpEntry>& entries() const;

  /// The SDPA sparse format (.dat-s) that the sdpa, csdp and dsdp5 commands read.
  void WriteSdpaSparse(std::ostream& os) const;

  /// λ_min of every block of F(x) (F(x) ⪰ 0 means all are ≥ 0). x[i-1] is variable i.
  std::vector<double> BlockMinEigenvalues(const std::vector<double>& x) const;

 private:
  int num_variables_ = 0;
  std::vector<double> c_;
  std::vector<std::string> family_names_;
  std::vector<int> block_sizes_;
  std::vector<int> block_families_;
  mutable std::vector<SdpEntry> entries_;
  mutable bool sorted_ = true;
};

}  // namespace riderless::gains
