// The paper's prototype (Cerone et al. 2010, the numbers printed after eq. 4).
//
// Derivation of the roll-torque column E, which the paper does not print.
// The model comes from M q̈ + v C1 q̇ + (K0 + v² K2) q = [T_φ, T_δ], so
//   B = [0; M⁻¹ [0; 1]] = [0, 0, -0.339, 7.457]   (second column of M⁻¹),
//   E = [0; M⁻¹ [1; 0]]                            (first column of M⁻¹).
// M is symmetric, so M⁻¹ is symmetric: M⁻¹ = [[a, b], [b, d]] with b = -0.339, d = 7.457
// and only a unknown. The v-independent lower-left block of A is A21 = -M⁻¹ K0 with
// A21 = [[p, q], [r, s]] = [[13.67, 0.225], [4.857, 10.81]]. K0 (gravity stiffness of the
// benchmark form) is symmetric, so K0 = -M A21 symmetric ⇔ A21 M⁻¹ = -M⁻¹ K0 M⁻¹ symmetric:
//   (A21 M⁻¹)₁₂ = (A21 M⁻¹)₂₁  ⇔  p b + q d = r a + s b  ⇔  a = ((p − s) b + q d) / r
//   a = ((13.67 − 10.81)(−0.339) + 0.225 · 7.457) / 4.857 = 0.708285 / 4.857 ≈ 0.145827.
// With this a, det M⁻¹ = a d − b² ≈ 0.97252 > 0 and a > 0, so M is positive definite: the
// reconstruction is physically consistent. E = [0, 0, a, −0.339]. A roll torque also
// accelerates the steer (the −0.339), as the mass coupling M_φδ ≠ 0 requires.
//
// Sensitivity: the printed entries have 3–4 significant digits. Half a unit in the last
// printed digit of every entry moves a by at most ≈ ±0.0018 (±1.2 %) in the worst case, and
// by ≈ ±0.001 root-sum-square; the largest share comes from q = 0.225 (∂a/∂q = d/r ≈ 1.54).

#include "riderless/model/lpv_model.h"

#include <Eigen/LU>

namespace riderless::model {
namespace {

// The printed coefficients.
constexpr double kA31 = 13.67, kA32 = 0.225, kA32v2 = -1.319, kA33v = -0.164, kA34v = -0.552;
constexpr double kA41 = 4.857, kA42 = 10.81, kA42v2 = -1.125, kA43v = 3.621, kA44v = -2.388;
constexpr double kB3 = -0.339, kB4 = 7.457;

Matrix2 MInverse() {
  Matrix2 m_inv;
  m_inv << PaperRollInputGain(), kB3, kB3, kB4;
  return m_inv;
}

}  // namespace

double PaperRollInputGain() { return ((kA31 - kA42) * kB3 + kA32 * kB4) / kA41; }

LpvModel PaperPrototype() {
  Matrix4 a0 = Matrix4::Zero();
  Matrix4 a1 = Matrix4::Zero();
  Matrix4 a2 = Matrix4::Zero();
  a0(0, 2) = 1.0;
  a0(1, 3) = 1.0;
  a0(2, 0) = kA31;
  a0(2, 1) = kA32;
  a0(3, 0) = kA41;
  a0(3, 1) = kA42;
  a1(2, 2) = kA33v;
  a1(2, 3) = kA34v;
  a1(3, 2) = kA43v;
  a1(3, 3) = kA44v;
  a2(2, 1) = kA32v2;
  a2(3, 1) = kA42v2;
  Vector4 b(0.0, 0.0, kB3, kB4);
  Vector4 e(0.0, 0.0, PaperRollInputGain(), kB3);
  return LpvModel("paper", a0, a1, a2, b, e,
                  "Cerone et al. 2010, IEEE CSM 30(5), A(v) and B after eq. 4; E derived "
                  "from symmetry of M and K0");
}

SecondOrderMatrices PaperPrototypeSecondOrder() {
  const Matrix2 m = MInverse().inverse();
  const LpvModel paper = PaperPrototype();
  SecondOrderMatrices out;
  out.M = m;
  out.K0 = -m * paper.A0().bottomLeftCorner<2, 2>();
  out.C1 = -m * paper.A1().bottomRightCorner<2, 2>();
  out.K2 = -m * paper.A2().bottomLeftCorner<2, 2>();
  return out;
}

}  // namespace riderless::model
