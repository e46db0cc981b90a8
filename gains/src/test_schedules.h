#pragma once

// Private to the gains tests: small hand-made schedules (no solver involved).

#include <cmath>
#include <complex>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "riderless/gains/gain_schedule.h"

namespace riderless::gains::testing {

/// Three speeds 1, 2, 3 m/s with made-up SPD Y and K̄ on the paper's model; K = K̄·Y⁻¹.
inline GainSchedule SmallSchedule() {
  GainSchedule s;
  s.label = "test";
  s.model = model::PaperPrototype();
  s.speeds = {1.0, 2.0, 3.0};
  for (int j = 0; j < 3; ++j) {
    Matrix4 l;
    l << 1, 0, 0, 0,  //
        0.1 * j, 2, 0, 0,  //
        -0.3, 0.2, 3 + j, 0,  //
        0.4, -0.1 * j, 0.5, 4;
    const Matrix4 y = l * l.transpose();
    const RowVector4 kbar(-20.0 - j, 3.0, -5.0 + j, 1.5);
    s.Y.push_back(y);
    s.Kbar.push_back(kbar);
    s.K.push_back(y.llt().solve(kbar.transpose()).transpose());
  }
  s.design.solver = "sdpa";
  s.design.status = "optimal";
  s.design.objective = "test";
  s.certified_range = {1.0, 3.0};
  s.schedule_id = ComputeScheduleId(s);
  return s;
}

/// u = K·x placing the poles of A + B·K at (−ζω ± jω√(1 − ζ²)) for the two (ω, ζ) pairs
/// (Ackermann's formula).
inline RowVector4 PlacePoles(const Matrix4& a, const Vector4& b, double w1, double z1, double w2,
                             double z2) {
  // p(s) = (s² + 2ζ₁ω₁s + ω₁²)(s² + 2ζ₂ω₂s + ω₂²)
  const Matrix4 i = Matrix4::Identity();
  const Matrix4 p = (a * a + 2 * z1 * w1 * a + w1 * w1 * i) * (a * a + 2 * z2 * w2 * a + w2 * w2 * i);
  Matrix4 ctrb;
  ctrb << b, a * b, a * a * b, a * a * a * b;
  const RowVector4 last(0, 0, 0, 1);
  return -(last * ctrb.inverse() * p);
}

/// The Y ≻ 0 with a·Y + Y·aᵀ = −q (a Hurwitz), by the Kronecker form.
inline Matrix4 Lyapunov(const Matrix4& a, const Matrix4& q) {
  Eigen::Matrix<double, 16, 16> k = Eigen::Matrix<double, 16, 16>::Zero();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      for (int m = 0; m < 4; ++m) {
        k(4 * r + c, 4 * m + c) += a(r, m);  // (aY)_rc = Σ_m a_rm Y_mc
        k(4 * r + c, 4 * r + m) += a(c, m);  // (Y aᵀ)_rc = Σ_m Y_rm a_cm
      }
    }
  }
  Eigen::Matrix<double, 16, 1> rhs;
  for (int n = 0; n < 16; ++n) rhs(n) = -q(n / 4, n % 4);
  const Eigen::Matrix<double, 16, 1> y = k.fullPivLu().solve(rhs);
  Matrix4 out;
  for (int n = 0; n < 16; ++n) out(n / 4, n % 4) = y(n);
  return 0.5 * (out + out.transpose());
}

/// A schedule built to pass the fine check but fail between its samples: one segment
/// [2.0, 2.05] m/s of the paper's bicycle (ρ = 0, α = 0), from (εY_A, εK_A·Y_A) to
/// (Y_B, K_B·Y_B) with ε = 1e-5. K_A places the poles at ω 6 ζ 0.65 and ω 8 ζ 0.8, K_B at
/// ω 4 ζ 0.85 and ω 3 ζ 0.8; Y_A, Y_B are Lyapunov matrices of those closed loops (for
/// Q = diag(0.1, 1, 1, 0.1) and diag(1e-3, 1, 1e-5, 1)) that do not satisfy the sector LMI
/// (the fine check samples poles, not the LMIs; with sector certificates at both ends the
/// mixture could not leave the sector on so short a segment).
/// K(v) = K̄(v)·Y(v)⁻¹ is K_A at 2.0 m/s and within 1e-4 of K_B from the first fine sample
/// (2.005 m/s) on, so every sample is inside the region; in between, near 2.000003 m/s, the
/// weights of the two ends are alike and the poles' damping falls to about 0.13. Found by a
/// random search over pole sets and diagonal Q (the numbers above are that search's).
inline GainSchedule BetweenSamplesTrap() {
  const model::LpvModel m = model::PaperPrototype();
  const double va = 2.0, vb = 2.05, eps = 1e-5;
  const RowVector4 ka = PlacePoles(m.A(va), m.B(), 6, 0.65, 8, 0.8);
  const RowVector4 kb = PlacePoles(m.A(vb), m.B(), 4, 0.85, 3, 0.8);
  const Matrix4 ya = Lyapunov(m.A(va) + m.B() * ka, Vector4(0.1, 1, 1, 0.1).asDiagonal());
  const Matrix4 yb = Lyapunov(m.A(vb) + m.B() * kb, Vector4(1e-3, 1, 1e-5, 1).asDiagonal());
  GainSchedule s;
  s.label = "between-samples";
  s.model = m;
  s.speeds = {va, vb};
  s.Y = {eps * ya, yb};
  s.Kbar = {eps * ka * ya, kb * yb};
  for (int j = 0; j < 2; ++j) s.K.push_back(s.Y[j].llt().solve(s.Kbar[j].transpose()).transpose());
  s.design.v_min = va;
  s.design.v_max = vb;
  s.design.grid_intervals = 1;
  s.design.rho = 0.0;
  s.design.decay_rate = 0.0;
  s.design.solver = "none";
  s.design.status = "built by hand (test)";
  s.design.objective = "pass the fine check, fail between its samples";
  s.certified_range = {va, vb};
  s.schedule_id = ComputeScheduleId(s);
  return s;
}

}  // namespace riderless::gains::testing
