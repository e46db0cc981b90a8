#pragma once

/// @file
/// The bicycle as a linear-parameter-varying system in its forward speed v (the paper's
/// eq. 2):  ẋ = A(v)·x + B·u + E·T_φ,  with
///   x = [φ, δ, φ̇, δ̇]  (roll and steer angle in rad, their rates in rad/s),
///   u = T_δ           (steering torque about the steer axis, N·m),
///   T_φ               (roll-torque disturbance about the rear-frame roll axis, N·m).
/// Signs follow the benchmark bicycle (Meijaard et al. 2007): x forward, z down, so a
/// positive roll leans the bicycle to the right and a positive steer turns it right.
///
/// Every model of a bicycle linearised about upright straight-ahead motion at speed v has
/// A(v) = A0 + v·A1 + v²·A2 (from M q̈ + v C1 q̇ + (K0 + v² K2) q = f), so that is the one
/// representation; where the model came from is recorded in `name()` and `source()`.

#include <string>

#include <Eigen/Core>

namespace riderless::model {

using Vector4 = Eigen::Matrix<double, 4, 1>;
using Matrix4 = Eigen::Matrix<double, 4, 4>;
using Matrix2 = Eigen::Matrix<double, 2, 2>;

class LpvModel {
 public:
  /// A(v) = a0 + v·a1 + v²·a2. Throws std::invalid_argument if any entry is not finite
  /// (the message names the matrix and the entry). `source` is free text saying where the
  /// coefficients came from (a paper, a parameter file); it is not compared by SameAs.
  LpvModel(std::string name, Matrix4 a0, Matrix4 a1, Matrix4 a2, Vector4 b, Vector4 e,
           std::string source = {});

  /// The state matrix at speed v (m/s).
  Matrix4 A(double v) const { return a0_ + v * a1_ + (v * v) * a2_; }
  /// Steering-torque input column (per N·m).
  const Vector4& B() const { return b_; }
  /// Roll-torque disturbance input column (per N·m).
  const Vector4& E() const { return e_; }

  const Matrix4& A0() const { return a0_; }
  const Matrix4& A1() const { return a1_; }
  const Matrix4& A2() const { return a2_; }

  /// Short identifier, e.g. "paper" or "benchmark", or the parameter file's name.
  const std::string& name() const { return name_; }
  /// Where the coefficients came from, e.g. "Cerone et al. 2010, after eq. 4".
  const std::string& source() const { return source_; }

  /// True when both models have the same name and coefficients to within `tol` (absolute,
  /// per entry): a gain schedule designed for one is valid for the other.
  bool SameAs(const LpvModel& other, double tol = 1e-9) const;

 private:
  std::string name_;
  std::string source_;
  Matrix4 a0_, a1_, a2_;
  Vector4 b_, e_;
};

/// The paper's prototype exactly as printed (Cerone et al. 2010, the A(v) and B after eq. 4).
/// The paper does not print M, so the roll-torque column E is derived: see paper_model.cc.
LpvModel PaperPrototype();

/// The second-order matrices of M q̈ + v C1 q̇ + (K0 + v² K2) q = f (K0 includes gravity).
struct SecondOrderMatrices {
  Matrix2 M, C1, K0, K2;
};

/// The paper prototype's M, C1, K0, K2 as reconstructed from the printed A(v) and B (the
/// derivation is in paper_model.cc and model/README.md). M⁻¹ = [[a, -0.339], [-0.339, 7.457]]
/// with a = PaperRollInputGain().
SecondOrderMatrices PaperPrototypeSecondOrder();

/// The derived entry a = (M⁻¹)₁₁ of the paper prototype, ≈ 0.14583 rad/s² per N·m: the roll
/// acceleration per unit roll torque, i.e. E = [0, 0, a, -0.339].
double PaperRollInputGain();

/// A model from the second-order form M q̈ + v C1 q̇ + (K0 + v² K2) q = f, q = [φ, δ],
/// f = [T_φ, T_δ]. K0 here already includes gravity (the benchmark's g·K0).
/// Throws std::invalid_argument if M is not symmetric positive definite.
///   A0 = [[0, I], [-M⁻¹K0, 0]],  A1 = [[0, 0], [0, -M⁻¹C1]],  A2 = [[0, 0], [-M⁻¹K2, 0]],
///   B = [0; M⁻¹[0; 1]],  E = [0; M⁻¹[1; 0]].
LpvModel FromSecondOrder(std::string name, const Matrix2& M, const Matrix2& C1,
                         const Matrix2& K0, const Matrix2& K2, std::string source = {});

}  // namespace riderless::model
