#include "riderless/model/analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>

namespace riderless::model {
namespace {

using Complex = std::complex<double>;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool IsReal(const Complex& z) {
  // Eigen's real Schur form gives exactly 0 imaginary parts for real eigenvalues; the
  // tolerance only guards against a future change there.
  return std::abs(z.imag()) <= 1e-12 * (1.0 + std::abs(z));
}

void ValidateSearch(const SpeedSearch& s) {
  if (!(std::isfinite(s.v_min) && std::isfinite(s.v_max) && s.v_max > s.v_min &&
        std::isfinite(s.grid_step) && s.grid_step > 0 && std::isfinite(s.tolerance) &&
        s.tolerance > 0)) {
    std::ostringstream os;
    os << "SpeedSearch {v_min = " << s.v_min << ", v_max = " << s.v_max
       << ", grid_step = " << s.grid_step << ", tolerance = " << s.tolerance
       << "}: expected finite v_min < v_max and positive grid_step and tolerance";
    throw std::invalid_argument(os.str());
  }
}

// Largest real part among the oscillatory (complex) eigenvalues; -inf if all are real.
double OscillatoryMax(const LpvModel& m, double v) {
  double out = -kInf;
  for (const Complex& z : Eigenvalues(m, v))
    if (!IsReal(z)) out = std::max(out, z.real());
  return out;
}

// Largest real eigenvalue; -inf if there is none.
double RealMax(const LpvModel& m, double v) {
  double out = -kInf;
  for (const Complex& z : Eigenvalues(m, v))
    if (IsReal(z)) out = std::max(out, z.real());
  return out;
}

// First v in [from, to] where f goes from `before_positive` sign to the other one, located by
// a grid scan and bisection. f may be -inf where the mode does not exist; such points only
// count as "not positive" when they are the end of a finite crossing, so they are skipped.
template <typename F>
std::optional<double> FindCrossing(F f, double from, double to, const SpeedSearch& s,
                                   bool before_positive) {
  auto side = [before_positive](double value) {
    return before_positive ? value > 0.0 : value <= 0.0;
  };
  double v0 = from;
  double f0 = f(v0);
  const auto n = static_cast<long>(std::ceil((to - from) / s.grid_step));
  for (long i = 1; i <= n; ++i) {
    const double v1 = std::min(to, from + static_cast<double>(i) * s.grid_step);
    const double f1 = f(v1);
    if (std::isfinite(f0) && std::isfinite(f1) && side(f0) && !side(f1)) {
      double lo = v0, hi = v1;
      while (hi - lo > s.tolerance) {
        const double mid = 0.5 * (lo + hi);
        const double fm = f(mid);
        if (!std::isfinite(fm)) break;  // mode vanished inside the bracket: keep the bracket
        (side(fm) ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    v0 = v1;
    f0 = f1;
  }
  return std::nullopt;
}

}  // namespace

std::array<Complex, 4> Eigenvalues(const LpvModel& model, double v) {
  Eigen::EigenSolver<Matrix4> solver(model.A(v), /*computeEigenvectors=*/false);
  std::array<Complex, 4> out;
  for (int i = 0; i < 4; ++i) out[i] = solver.eigenvalues()(i);
  std::sort(out.begin(), out.end(), [](const Complex& a, const Complex& b) {
    return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
  });
  return out;
}

double MaxRealPart(const LpvModel& model, double v) { return Eigenvalues(model, v)[0].real(); }

std::optional<double> WeaveSpeed(const LpvModel& model, const SpeedSearch& search) {
  ValidateSearch(search);
  return FindCrossing([&](double v) { return OscillatoryMax(model, v); }, search.v_min,
                      search.v_max, search, /*before_positive=*/true);
}

std::optional<double> CapsizeSpeed(const LpvModel& model, const SpeedSearch& search) {
  ValidateSearch(search);
  const std::optional<double> weave = WeaveSpeed(model, search);
  const double from = weave.value_or(search.v_min);
  return FindCrossing([&](double v) { return RealMax(model, v); }, from, search.v_max, search,
                      /*before_positive=*/false);
}

ControllabilityReport Controllability(const LpvModel& model, double v) {
  const Matrix4 a = model.A(v);
  const Vector4& b = model.B();
  ControllabilityReport r;
  r.v = v;

  Matrix4 krylov;
  Vector4 col = b;
  for (int k = 0; k < 4; ++k) {
    krylov.col(k) = col / col.norm();
    col = a * col;
  }
  const Eigen::JacobiSVD<Matrix4> ksvd(krylov);
  r.scaled_krylov = ksvd.singularValues()(3) / ksvd.singularValues()(0);

  const double a_norm = std::max(Eigen::JacobiSVD<Matrix4>(a).singularValues()(0), 1e-300);
  Eigen::EigenSolver<Matrix4> solver(a, /*computeEigenvectors=*/true);
  const Eigen::Matrix4cd vecs = solver.eigenvectors();
  Eigen::FullPivLU<Eigen::Matrix4cd> lu(vecs);
  // The eigenvector matrix is (numerically) singular where two eigenvalues merge.
  const bool defective = !lu.isInvertible() || Eigen::JacobiSVD<Eigen::Matrix4cd>(vecs)
                                                       .singularValues()(3) < 1e-7;
  Eigen::Matrix4cd left;
  if (!defective) left = lu.inverse();  // rows are left eigenvectors wᴴ
  const Eigen::Vector4cd bc = b.cast<Complex>();

  const std::array<Complex, 4> sorted = Eigenvalues(model, v);
  r.worst_unstable_pbh = kInf;
  for (int i = 0; i < 4; ++i) {
    const Complex lambda = sorted[i];
    Eigen::Matrix<Complex, 4, 5> pbh;
    pbh.leftCols<4>() = (lambda * Eigen::Matrix4cd::Identity() - a.cast<Complex>()) / a_norm;
    pbh.col(4) = bc / b.norm();
    const double sigma_min = Eigen::JacobiSVD<Eigen::Matrix<Complex, 4, 5>>(pbh)
                                 .singularValues()(3);
    double modal = kNan;
    if (!defective) {
      // Find the solver's index of this eigenvalue.
      int best = 0;
      for (int j = 1; j < 4; ++j)
        if (std::abs(solver.eigenvalues()(j) - lambda) < std::abs(solver.eigenvalues()(best) - lambda))
          best = j;
      const Eigen::RowVector4cd w = left.row(best);
      modal = std::abs((w * bc)(0)) / (w.norm() * b.norm());
    }
    r.modes[i] = ModeControllability{lambda, sigma_min, modal};
    if (lambda.real() >= 0.0) r.worst_unstable_pbh = std::min(r.worst_unstable_pbh, sigma_min);
  }
  return r;
}

std::vector<ControllabilityReport> ControllabilityOverSpeeds(const LpvModel& model,
                                                             double start, double stop,
                                                             double step) {
  if (!(std::isfinite(start) && std::isfinite(stop) && std::isfinite(step) && step > 0 &&
        stop >= start)) {
    std::ostringstream os;
    os << "ControllabilityOverSpeeds: range " << start << ":" << stop << ":" << step
       << "; expected finite start ≤ stop and step > 0";
    throw std::invalid_argument(os.str());
  }
  std::vector<ControllabilityReport> out;
  const auto n = static_cast<long>(std::floor((stop - start) / step + 1e-9));
  for (long i = 0; i <= n; ++i) out.push_back(Controllability(model, start + static_cast<double>(i) * step));
  return out;
}

}  // namespace riderless::model
