#include "test_gains.h"

#include <Eigen/LU>

namespace riderless::plant::testing {

std::array<double, 4> PlacePoles(const model::LpvModel& m, double v,
                                 const std::array<std::complex<double>, 4>& poles) {
  const model::Matrix4 a = m.A(v);
  const model::Vector4& b = m.B();
  model::Matrix4 c;
  c << b, a * b, a * a * b, a * a * a * b;
  // Characteristic polynomial coefficients of the desired poles: s⁴ + p3 s³ + ... + p0.
  std::complex<double> coef[5] = {1, 0, 0, 0, 0};
  for (const auto& p : poles) {
    for (int i = 4; i >= 1; --i) coef[i] = coef[i] - p * coef[i - 1];
  }
  const model::Matrix4 id = model::Matrix4::Identity();
  const model::Matrix4 pa = a * a * a * a + coef[1].real() * a * a * a +
                            coef[2].real() * a * a + coef[3].real() * a + coef[4].real() * id;
  // Ackermann: K_std = e4ᵀ C⁻¹ p(A) places eig(A − B K_std); u = K x with K = −K_std.
  const Eigen::RowVector4d e4(0, 0, 0, 1);
  const Eigen::RowVector4d k_std = e4 * c.inverse() * pa;
  return {-k_std(0), -k_std(1), -k_std(2), -k_std(3)};
}

std::array<double, 4> WalkingPaceGain() {
  return PlacePoles(model::PaperPrototype(), 1.0,
                    {std::complex<double>(-2, 1), std::complex<double>(-2, -1),
                     std::complex<double>(-3, 0), std::complex<double>(-4, 0)});
}

}  // namespace riderless::plant::testing
