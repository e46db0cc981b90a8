#include "riderless/gains/delay_margin.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <unsupported/Eigen/MatrixFunctions>

#include "riderless/gains/gain_schedule_evaluator.h"

namespace riderless::gains {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Matrix5 = Eigen::Matrix<double, 5, 5>;

// exp([[A, B], [0, 0]]·t) = [[e^{At}, ∫₀ᵗ e^{As} ds B], [0, 1]] (Van Loan): the transition and
// the input integral of a held input over t, from one Padé scaling-and-squaring exponential.
void HeldInputTransition(const Matrix4& a, const Vector4& b, double t, Matrix4* phi,
                         Vector4* gamma) {
  Matrix5 m = Matrix5::Zero();
  m.topLeftCorner<4, 4>() = a * t;
  m.topRightCorner<4, 1>() = b * t;
  const Matrix5 e = m.exp();
  *phi = e.topLeftCorner<4, 4>();
  *gamma = e.topRightCorner<4, 1>();
}

// τ = d·T + τ_f with d whole periods and 0 ≤ τ_f < T. A τ that is a whole number of periods up
// to rounding (0.02 s / 0.01 s = 1.9999…) goes to τ_f = 0, not to τ_f ≈ T: the two are the
// same loop (Γ₀ → 0, Γ₁ → Γ as τ_f → T), but the latter carries one more state.
void SplitDelay(double tau, double period, int* d, double* tau_f) {
  double whole = std::floor(tau / period);
  double frac = tau - whole * period;
  if (frac > period * (1.0 - 1e-9)) {
    whole += 1.0;
    frac = 0.0;
  }
  *d = static_cast<int>(whole);
  *tau_f = std::max(0.0, frac);
}

std::string Num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

}  // namespace

void ValidateDelayMarginOptions(const DelayMarginOptions& o) {
  auto require = [](bool ok, const char* what, double value, const char* expected) {
    if (!ok) {
      throw std::invalid_argument(std::string("delay margin: ") + what + " = " + Num(value) +
                                  "; expected " + expected);
    }
  };
  require(std::isfinite(o.period_s) && o.period_s > 0, "period_s", o.period_s, "a period > 0");
  require(std::isfinite(o.scan_step_s) && o.scan_step_s > 0 && o.scan_step_s <= o.period_s,
          "scan_step_s", o.scan_step_s, "0 < step <= the period");
  require(std::isfinite(o.resolution_s) && o.resolution_s > 0 && o.resolution_s <= o.scan_step_s,
          "resolution_s", o.resolution_s, "0 < resolution <= the scan step");
  // 100 000 periods of held inputs would be a 100 005-state matrix: far past anything useful.
  require(std::isfinite(o.max_delay_s) && o.max_delay_s > 0 && o.max_delay_s <= 1000 * o.period_s,
          "max_delay_s", o.max_delay_s, "0 < cap <= 1000 periods");
  require(std::isfinite(o.phi0_deg), "phi0_deg", o.phi0_deg, "a finite roll");
  require(std::isfinite(o.fall_roll_deg) && std::abs(o.phi0_deg) < o.fall_roll_deg,
          "fall_roll_deg", o.fall_roll_deg, "a finite roll above |phi0|");
  require(o.recovered_fraction > 0 && o.recovered_fraction < 1, "recovered_fraction",
          o.recovered_fraction, "0 < fraction < 1");
  require(std::isfinite(o.recovery_time_s) && o.recovery_time_s > 0, "recovery_time_s",
          o.recovery_time_s, "a time > 0");
  require(o.max_lost_periods >= 0 && o.max_lost_periods * o.period_s < o.recovery_time_s,
          "max_lost_periods", o.max_lost_periods, ">= 0 and shorter than the recovery time");
}

DelayedDiscretization DiscretizeDelayed(const Matrix4& a, const Vector4& b, double period_s,
                                        double tau_f) {
  if (!(period_s > 0) || !std::isfinite(period_s) || !(tau_f >= 0) || !(tau_f < period_s)) {
    throw std::invalid_argument("DiscretizeDelayed: tau_f = " + Num(tau_f) + " s, T = " +
                                Num(period_s) + " s; expected 0 <= tau_f < T");
  }
  DelayedDiscretization out;
  // The new command acts over the last T − τ_f of the period; the held one over the first τ_f,
  // and what it did by τ_f is carried to the period's end by e^{A(T−τ_f)}.
  Matrix4 phi_late, phi_early;
  Vector4 gamma_early;
  HeldInputTransition(a, b, period_s - tau_f, &phi_late, &out.Gamma0);
  HeldInputTransition(a, b, tau_f, &phi_early, &gamma_early);
  out.Phi = phi_late * phi_early;
  out.Gamma1 = phi_late * gamma_early;
  return out;
}

Eigen::MatrixXd DelayedClosedLoop(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  double period_s, double tau_s) {
  return DelayedClosedLoop(a, b, k, {}, period_s, tau_s);
}

Eigen::MatrixXd DelayedClosedLoop(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const std::vector<double>& held, double period_s, double tau_s) {
  if (!(tau_s >= 0) || !std::isfinite(tau_s)) {
    throw std::invalid_argument("DelayedClosedLoop: tau = " + Num(tau_s) +
                                " s; expected a finite delay >= 0");
  }
  int d = 0;
  double tau_f = 0.0;
  SplitDelay(tau_s, period_s, &d, &tau_f);
  const DelayedDiscretization dd = DiscretizeDelayed(a, b, period_s, tau_f);
  // State z_k = [x_k, u_{k−1}, u_{k−2}, …]: index 4 + i holds u_{k−1−i}; as many held inputs
  // as the delay needs (d + 1) or the feedback reads, whichever is more.
  const int h = std::max(d + 1, static_cast<int>(held.size()));
  const int n = 4 + h;
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  // The command computed now: u_k = K x_k + Σ held[i−1] u_{k−i}.
  Eigen::RowVectorXd command = Eigen::RowVectorXd::Zero(n);
  command.head<4>() = k;
  for (std::size_t i = 0; i < held.size(); ++i) command(4 + static_cast<int>(i)) = held[i];
  m.topLeftCorner<4, 4>() = dd.Phi;
  if (d == 0) {
    m.topRows<4>() += dd.Gamma0 * command;  // this period's own command
  } else {
    m.block<4, 1>(0, 4 + d - 1) = dd.Gamma0;  // u_{k−d}
  }
  m.block<4, 1>(0, 4 + d) += dd.Gamma1;  // u_{k−d−1}
  m.row(4) = command;                    // the command computed now joins the queue
  for (int i = 1; i < h; ++i) m(4 + i, 4 + i - 1) = 1.0;  // and the queue shifts by one
  return m;
}

double DelayedSpectralRadius(const Matrix4& a, const Vector4& b, const RowVector4& k,
                             double period_s, double tau_s) {
  return DelayedSpectralRadius(a, b, k, {}, period_s, tau_s);
}

double DelayedSpectralRadius(const Matrix4& a, const Vector4& b, const RowVector4& k,
                             const std::vector<double>& held, double period_s, double tau_s) {
  const Eigen::MatrixXd m = DelayedClosedLoop(a, b, k, held, period_s, tau_s);
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  if (es.info() != Eigen::Success) {
    throw std::runtime_error("DelayedSpectralRadius: the eigenvalues did not converge");
  }
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

std::optional<double> DelayMargin(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const DelayMarginOptions& o) {
  return DelayMargin(a, b, k, {}, o);
}

std::optional<double> DelayMargin(const Matrix4& a, const Vector4& b, const RowVector4& k,
                                  const std::vector<double>& held, const DelayMarginOptions& o) {
  ValidateDelayMarginOptions(o);
  auto stable = [&](double tau) {
    return DelayedSpectralRadius(a, b, k, held, o.period_s, tau) < 1.0;
  };
  if (!stable(0.0)) return 0.0;
  // Scan up from 0 rather than bisect over [0, cap]: the stable set in τ need not be an
  // interval (a loop can regain stability at a larger delay), and the margin is the first loss.
  const int steps = static_cast<int>(std::ceil(o.max_delay_s / o.scan_step_s - 1e-9));
  double lo = 0.0;
  for (int i = 1; i <= steps; ++i) {
    const double tau = std::min(i * o.scan_step_s, o.max_delay_s);
    if (stable(tau)) {
      lo = tau;
      continue;
    }
    double hi = tau;
    while (hi - lo > o.resolution_s) {
      const double mid = 0.5 * (lo + hi);
      (stable(mid) ? lo : hi) = mid;
    }
    return lo;
  }
  return std::nullopt;
}

std::optional<int> LostPeriods(const Matrix4& a, const Vector4& b, const RowVector4& k,
                               double actuator_limit, const DelayMarginOptions& o) {
  return LostPeriods(a, b, k, {}, actuator_limit, o);
}

std::optional<int> LostPeriods(const Matrix4& a, const Vector4& b, const RowVector4& k,
                               const std::vector<double>& held, double actuator_limit,
                               const DelayMarginOptions& o) {
  ValidateDelayMarginOptions(o);
  if (!(actuator_limit > 0)) {
    throw std::invalid_argument("LostPeriods: actuator limit " + Num(actuator_limit) +
                                " N·m; expected > 0");
  }
  const DelayedDiscretization dd = DiscretizeDelayed(a, b, o.period_s, 0.0);
  const Vector4 x0(o.phi0_deg * kPi / 180.0, 0.0, 0.0, 0.0);
  const double fall = o.fall_roll_deg * kPi / 180.0;
  const double done = o.recovered_fraction * x0.norm();
  const int horizon = static_cast<int>(std::lround(o.recovery_time_s / o.period_s));
  // The controller's side: its own last commands (sent, whether they arrived or not), newest
  // first, and the command it computes from them.
  struct Loop {
    Vector4 x;
    std::vector<double> sent;
  };
  auto command = [&](Loop& s) {
    double u = k * s.x;
    for (std::size_t i = 0; i < held.size(); ++i) u += held[i] * s.sent[i];
    u = std::clamp(u, -actuator_limit, actuator_limit);
    if (!s.sent.empty()) {
      std::rotate(s.sent.rbegin(), s.sent.rbegin() + 1, s.sent.rend());
      s.sent.front() = u;
    }
    return u;
  };
  // From sample `start`, normal control until the bicycle falls or has recovered.
  auto recovers = [&](Loop s, int start) {
    for (int i = start; i < horizon; ++i) {
      if (!(std::abs(s.x(0)) < fall)) return false;
      if (s.x.norm() < done) return true;
      const double u = command(s);
      s.x = dd.Phi * s.x + dd.Gamma0 * u;
    }
    return false;
  };
  // The lost commands leave the torque at 0, its value before the first command, so the first
  // N periods are the open loop; its state (and what the controller sent) is carried from one
  // N to the next.
  Loop lost{x0, std::vector<double>(held.size(), 0.0)};
  for (int n = 0; n <= o.max_lost_periods; ++n) {
    if (!(std::abs(lost.x(0)) < fall) || !recovers(lost, n)) return n - 1;
    command(lost);
    lost.x = dd.Phi * lost.x;
  }
  return std::nullopt;
}

std::vector<DelayMarginAt> ScheduleDelayMargin(const GainSchedule& schedule,
                                               const model::LpvModel& model,
                                               const DelayMarginOptions& o) {
  ValidateDelayMarginOptions(o);
  const GainScheduleEvaluator eval(schedule);
  std::vector<double> speeds;
  for (double v : schedule.speeds) {
    if (v >= schedule.certified_range[0] && v <= schedule.certified_range[1]) speeds.push_back(v);
  }
  if (o.max_speeds >= 2 && speeds.size() > o.max_speeds) {
    std::vector<double> some;
    for (std::size_t i = 0; i < o.max_speeds; ++i) {
      some.push_back(speeds[i * (speeds.size() - 1) / (o.max_speeds - 1)]);
    }
    speeds = some;
  }
  std::vector<DelayMarginAt> out;
  for (double v : speeds) {
    const RowVector4 k = eval.EvaluateOnGrid(v).K;
    std::array<double, kMaxHeldInputs> held_at{};
    const int h = eval.EvaluateHeldOnGrid(v, &held_at);
    const std::vector<double> held(held_at.begin(), held_at.begin() + h);  // a design for a delay's
    DelayMarginAt m;
    m.v = v;
    // In ms, cut to 1 µs (86.56250000000001 → 86.5625): down, so the figure stays a stable delay.
    if (const auto tau = DelayMargin(model.A(v), model.B(), k, held, o)) {
      m.delay_ms = std::floor(*tau * 1e6) / 1e3;
    }
    m.lost_periods = LostPeriods(model.A(v), model.B(), k, held, schedule.design.actuator_limit, o);
    out.push_back(m);
  }
  return out;
}

std::optional<double> DelayMarginAtSpeed(const std::vector<DelayMarginAt>& margins, double v) {
  if (margins.empty()) return std::nullopt;
  std::size_t i = 0;
  while (i + 1 < margins.size() && margins[i + 1].v < v) ++i;
  const DelayMarginAt& lo = margins[i];
  const DelayMarginAt& hi = margins[std::min(i + 1, margins.size() - 1)];
  if (!lo.delay_ms || !hi.delay_ms) return std::nullopt;
  const double w = hi.v > lo.v ? std::clamp((v - lo.v) / (hi.v - lo.v), 0.0, 1.0) : 0.0;
  return *lo.delay_ms + w * (*hi.delay_ms - *lo.delay_ms);
}

std::optional<LeastMargin> LeastDelayMargin(const std::vector<DelayMarginAt>& margins,
                                            const std::vector<double>& speeds) {
  std::optional<LeastMargin> least;
  for (const double v : speeds) {
    const auto m = DelayMarginAtSpeed(margins, v);
    if (m && (!least || *m < least->delay_ms)) least = LeastMargin{*m, v};
  }
  return least;
}

namespace {

std::string DelayText(const DelayMarginAt& m, const DelayMarginOptions& o) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  if (m.delay_ms) {
    os << *m.delay_ms;
  } else {
    os << "> " << o.max_delay_s * 1e3;
  }
  return os.str();
}

std::string LostText(const DelayMarginAt& m, const DelayMarginOptions& o) {
  if (!m.lost_periods) return "> " + std::to_string(o.max_lost_periods);
  if (*m.lost_periods < 0) return "none (falls)";
  return std::to_string(*m.lost_periods);
}

}  // namespace

std::string FormatDelayMargin(const std::vector<DelayMarginAt>& margins,
                              const DelayMarginOptions& o, int max_rows) {
  if (margins.empty()) return "";
  // The least of each figure (a capped value counts as larger than any figure found).
  const auto cap_ms = o.max_delay_s * 1e3 + 1.0;
  const auto least_delay = std::min_element(margins.begin(), margins.end(), [&](auto& x, auto& y) {
    return x.delay_ms.value_or(cap_ms) < y.delay_ms.value_or(cap_ms);
  });
  const auto least_lost = std::min_element(margins.begin(), margins.end(), [&](auto& x, auto& y) {
    return x.lost_periods.value_or(o.max_lost_periods + 1) <
           y.lost_periods.value_or(o.max_lost_periods + 1);
  });
  std::ostringstream os;
  os << std::setprecision(4);
  os << "  delay margin          the sampled loop (T = " << o.period_s * 1e3
     << " ms) stays stable with a constant command delay up to " << DelayText(*least_delay, o)
     << " ms at every grid speed of the certified range (least at v = " << least_delay->v
     << " m/s); from phi0 = " << o.phi0_deg << " deg it recovers from " << LostText(*least_lost, o)
     << " lost commands in a row, torque held (least at v = " << least_lost->v << " m/s)\n";
  os << "      v [m/s]   delay [ms]   lost periods\n";
  // Rows: every stride-th speed from the first, and the last.
  const int n = static_cast<int>(margins.size());
  const int gaps = std::max(1, max_rows - 1);
  const int stride = std::max(1, (n - 1 + gaps - 1) / gaps);
  std::vector<int> rows;
  for (int i = 0; i < n; i += stride) rows.push_back(i);
  if (rows.back() != n - 1) rows.push_back(n - 1);
  for (int i : rows) {
    const DelayMarginAt& m = margins[static_cast<size_t>(i)];
    os << std::fixed << std::setprecision(3) << "  " << std::setw(11) << m.v << std::setw(13)
       << DelayText(m, o) << std::setw(15) << LostText(m, o) << "\n";
  }
  return os.str();
}

}  // namespace riderless::gains
