#include "riderless/gains/robustness.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/sdp_problem.h"
#include "riderless/gains/sdp_solver.h"
#include "riderless/model/discretize.h"

namespace riderless::gains {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;

double SpectralRadius(const Matrix4& m) {
  return Eigen::EigenSolver<Matrix4>(m, false).eigenvalues().cwiseAbs().maxCoeff();
}

double MaxRealPart(const Matrix4& m) {
  return Eigen::EigenSolver<Matrix4>(m, false).eigenvalues().real().maxCoeff();
}

// The interval around s = 1 where stable(s) holds: outward by `next` until it fails or passes
// the limit (then the limit: 0 below, +∞ above), the crossing refined by bisection.
FactorRange StableInterval(const std::function<bool(double)>& stable, double step, bool log_steps,
                           double lo_limit, double hi_limit) {
  auto edge = [&](double dir, double limit) {
    double inside = 1.0;
    for (int i = 1;; ++i) {
      const double s = log_steps ? std::pow(1.0 + step, dir * i) : 1.0 + dir * step * i;
      if ((dir > 0 && s > limit) || (dir < 0 && s < limit)) {
        return stable(limit) ? (dir > 0 ? kInf : limit) : limit;
      }
      if (!stable(s)) {
        double a = inside, b = s;  // stable at a, not at b
        while (std::abs(b - a) > 1e-4 * std::max(1.0, std::abs(a))) {
          const double m = 0.5 * (a + b);
          (stable(m) ? a : b) = m;
        }
        return a;
      }
      inside = s;
    }
  };
  return {edge(-1.0, lo_limit), edge(+1.0, hi_limit)};
}

struct Sampled {
  Matrix4 ad;
  Vector4 bd;
};

// The balanced disk margin of L(z) = −K(zI − A_d)⁻¹B_d: α and the frequency (rad/s).
std::pair<double, double> DiskMargin(const Sampled& p, const RowVector4& k, double dt) {
  const Eigen::Matrix4cd ad = p.ad.cast<std::complex<double>>();
  const Eigen::Vector4cd bd = p.bd.cast<std::complex<double>>();
  const Eigen::RowVector4cd kc = k.cast<std::complex<double>>();
  auto peak = [&](double theta) {
    const std::complex<double> z = std::polar(1.0, theta);
    const Eigen::Vector4cd x = (z * Eigen::Matrix4cd::Identity() - ad).partialPivLu().solve(bd);
    const std::complex<double> l = -(kc * x)(0);
    return std::abs((1.0 - l) / (2.0 * (1.0 + l)));
  };
  // A log grid over (0, π] (θ = ω·dt), then golden-section search around its maximum.
  constexpr int kPoints = 4000;
  double best = peak(std::numbers::pi), best_theta = std::numbers::pi;
  std::vector<double> grid(kPoints);
  for (int i = 0; i < kPoints; ++i) {
    grid[i] = 1e-5 * std::pow(std::numbers::pi / 1e-5, static_cast<double>(i) / (kPoints - 1));
    const double m = peak(grid[i]);
    if (m > best) {
      best = m;
      best_theta = grid[i];
    }
  }
  const auto it = std::lower_bound(grid.begin(), grid.end(), best_theta);
  double a = it == grid.begin() ? grid.front() : *(it - 1);
  double b = it + 1 >= grid.end() ? grid.back() : *(it + 1);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 60; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    (peak(c) > peak(d) ? b : a) = peak(c) > peak(d) ? d : c;
  }
  const double theta = 0.5 * (a + b);
  if (peak(theta) > best) {
    best = peak(theta);
    best_theta = theta;
  }
  return {1.0 / best, best_theta / dt};
}

// Whether the saturated sampled loop recovers from [φ0, 0, 0, 0].
bool Recovers(const Sampled& p, const RowVector4& k, double limit, double phi0,
              const RobustnessOptions& o) {
  Vector4 x(phi0, 0, 0, 0);
  const auto steps = static_cast<int>(std::lround(o.sim_duration_s / o.period_s));
  for (int i = 0; i < steps; ++i) {
    const double u = std::clamp((k * x)(0), -limit, limit);
    x = p.ad * x + p.bd * u;
    if (!x.allFinite() || std::abs(x(0)) > o.fall_angle_deg * kDeg) return false;
  }
  return x.norm() < 1e-3 * std::abs(phi0);
}

double SimulatedRecoverableRoll(const Sampled& p, const RowVector4& k, double limit,
                                const RobustnessOptions& o) {
  constexpr double kStep = 0.25, kMax = 60.0;
  double ok = 0.0;
  for (double d = kStep; d <= kMax + 1e-9; d += kStep) {
    if (!Recovers(p, k, limit, d * kDeg, o)) {
      double a = ok, b = d;
      while (b - a > 0.01) {
        const double m = 0.5 * (a + b);
        (Recovers(p, k, limit, m * kDeg, o) ? a : b) = m;
      }
      return a;
    }
    ok = d;
  }
  return kMax;
}

// The invariant-ellipsoid bound for one θ: the largest φ0 (deg) with [φ0, 0, 0, 0] in an
// ellipsoid {xᵀPx ≤ c} that the loop provably keeps and shrinks, and inside which |φ| stays
// below the fall angle; 0 if none was verified. `scale` (rad): the size of roll expected.
double EllipsoidBound(const Sampled& p, const RowVector4& k, double limit, double theta,
                      double fall, double scale, const SdpSolver& solver) {
  // In the scaled state [φ, δ, φ̇/10, δ̇/10]/scale the SDP's entries are of one size.
  const Vector4 t_diag = Vector4(1.0, 1.0, 0.1, 0.1) / scale;
  const Matrix4 t = t_diag.asDiagonal(), t_inv = t_diag.cwiseInverse().asDiagonal();
  SdpProblem sdp;
  const int w0 = sdp.AddVariables(10), tv = sdp.AddVariables(1);
  const int fam = sdp.AddFamily("invariant ellipsoid");
  AffineMatrix w(4, 4);
  int var = w0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      Eigen::MatrixXd e = Eigen::MatrixXd::Zero(4, 4);
      e(i, j) = e(j, i) = 1.0;
      w = w + AffineMatrix::Variable(var++, e);
    }
  }
  const Eigen::MatrixXd ks = k * t_inv;
  for (const double lambda : {theta, 1.0}) {
    const Eigen::MatrixXd a = t * (p.ad + lambda * p.bd * k) * t_inv;
    const AffineMatrix m = AffineMatrix::Blocks(w, w * a.transpose(), a * w, w) -
                           AffineMatrix::Constant(1e-9 * Eigen::MatrixXd::Identity(8, 8));
    sdp.AddLmi(m, +1, fam);
  }
  const double u_max = limit / theta;
  sdp.AddLmi(AffineMatrix::Constant(Eigen::MatrixXd::Constant(1, 1, u_max * u_max)) -
                 ks * w * ks.transpose(), +1, fam);
  const double fall_s = fall / scale;  // |φ| ≤ the fall angle throughout the ellipsoid
  Eigen::MatrixXd e1 = Eigen::MatrixXd::Zero(1, 4);
  e1(0, 0) = 1.0;
  sdp.AddLmi(AffineMatrix::Constant(Eigen::MatrixXd::Constant(1, 1, fall_s * fall_s)) -
                 e1 * w * e1.transpose(), +1, fam);
  const AffineMatrix te1 = AffineMatrix::Variable(tv, e1);
  sdp.AddLmi(AffineMatrix::Blocks(AffineMatrix::Constant(Eigen::MatrixXd::Identity(1, 1)), te1,
                                  te1.transpose(), w), +1, fam);
  sdp.SetObjective(tv, -1.0);
  const SdpSolution sol = solver.Solve(sdp, {});
  if (sol.x.size() != 11) return 0.0;
  // Verify what came back: W ≻ 0 and the decrease at both ends of [θ, 1], with P = W⁻¹ itself.
  Matrix4 ws = w.Evaluate(sol.x);
  ws = 0.5 * (ws + ws.transpose());
  const Matrix4 wo = t_inv * ws * t_inv;  // back to [φ, δ, φ̇, δ̇] in rad
  Eigen::LLT<Matrix4> llt(wo);
  if (llt.info() != Eigen::Success) return 0.0;
  const Matrix4 pm = llt.solve(Matrix4::Identity());
  for (const double lambda : {theta, 1.0}) {
    const Matrix4 a = p.ad + lambda * p.bd * k;
    const Matrix4 d = a.transpose() * pm * a - pm;
    if (Eigen::SelfAdjointEigenSolver<Matrix4>(0.5 * (d + d.transpose())).eigenvalues().maxCoeff() >= 0) {
      return 0.0;
    }
  }
  // The largest level with {xᵀPx ≤ c} inside {|Kx| ≤ ū/θ} and {|φ| ≤ fall}.
  const double c = std::min(u_max * u_max / (k * wo * k.transpose())(0, 0), fall * fall / wo(0, 0));
  return std::sqrt(c / pm(0, 0)) / kDeg;
}

}  // namespace

SpeedRobustness RobustnessAt(const GainSchedule& schedule, const model::LpvModel& bicycle, double v,
                             const RobustnessOptions& o) {
  const GainScheduleEvaluator eval(schedule);
  const double limit = o.actuator_limit > 0 ? o.actuator_limit : schedule.design.actuator_limit;
  const model::DiscreteModel d = model::DiscretizeZoh(bicycle, v, o.period_s);
  const Sampled p{d.Ad, d.Bd};
  const RowVector4 k = eval.Evaluate(v).K;
  SpeedRobustness r;
  r.v = v;
  r.spectral_radius = SpectralRadius(p.ad + p.bd * k);
  r.stable = r.spectral_radius < 1.0;
  if (!r.stable) return r;
  r.speed_scale = StableInterval(
      [&](double s) { return SpectralRadius(p.ad + p.bd * eval.Evaluate(s * v).K) < 1.0; }, 0.005,
      false, 0.0, 4.0);
  r.speed_scale_continuous = StableInterval(
      [&](double s) { return MaxRealPart(bicycle.A(v) + bicycle.B() * eval.Evaluate(s * v).K) < 0; },
      0.005, false, 0.0, 4.0);
  r.tolerated_speed_error = std::min(1.0 - r.speed_scale.lo, r.speed_scale.hi - 1.0);
  r.gain = StableInterval([&](double s) { return SpectralRadius(p.ad + s * p.bd * k) < 1.0; }, 0.01,
                          true, 1e-3, 1e3);
  if (r.gain.lo <= 1e-3 && SpectralRadius(p.ad) < 1.0) r.gain.lo = 0.0;  // stable open loop
  const auto [alpha, w] = DiskMargin(p, k, o.period_s);
  r.disk_alpha = alpha;
  r.disk_frequency = w;
  r.disk_gain = alpha < 2 ? FactorRange{(2 - alpha) / (2 + alpha), (2 + alpha) / (2 - alpha)}
                          : FactorRange{0.0, kInf};
  r.disk_phase_deg = 2 * std::atan(alpha / 2) / kDeg;
  for (int t = 0; t < model::kModelTerms; ++t) {
    r.model_terms[t] = StableInterval(
        [&](double s) {
          std::array<double, model::kModelTerms> f{1.0, 1.0, 1.0, 1.0};
          f[t] = s;
          const model::DiscreteModel m = model::DiscretizeZoh(model::ScaleModelTerms(bicycle, f), v, o.period_s);
          return SpectralRadius(m.Ad + m.Bd * k) < 1.0;
        },
        0.01, false, 0.0, 4.0);
  }
  {
    const Matrix4 closed = bicycle.A(v) + bicycle.B() * k;
    const Vector4 e1(1, 0, 0, 0);
    const Vector4 x = -closed.partialPivLu().solve(bicycle.B() * (k * e1)(0));
    r.offset_lean_per_deg = x(0);
    r.offset_steer_per_deg = x(1);
    r.offset_torque_per_deg = (k * (x + e1))(0) * kDeg;
    r.offset_held_deg = limit / std::abs(r.offset_torque_per_deg);
  }
  r.roll_simulated_deg = SimulatedRecoverableRoll(p, k, limit, o);
  const auto solver = MakeSdpSolver(o.solver);
  const double scale = std::max(r.roll_simulated_deg, 0.1) * kDeg;
  for (const double theta : o.thetas) {
    const double b = EllipsoidBound(p, k, limit, theta, o.fall_angle_deg * kDeg, scale, *solver);
    if (b > r.roll_bound_deg) {
      r.roll_bound_deg = b;
      r.roll_bound_theta = theta;
    }
  }
  return r;
}

ClampedSpeeds ClampedStability(const GainSchedule& schedule, const model::LpvModel& bicycle,
                               double edge, double limit, double period_s) {
  const GainScheduleEvaluator eval(schedule);
  auto stable = [&](double v) {
    const model::DiscreteModel d = model::DiscretizeZoh(bicycle, v, period_s);
    return SpectralRadius(d.Ad + d.Bd * eval.Evaluate(v).K) < 1.0;
  };
  ClampedSpeeds out{edge, std::numeric_limits<double>::quiet_NaN(), limit};
  constexpr double kStep = 0.005;
  const double dir = limit < edge ? -1.0 : 1.0;
  if (!stable(edge)) return out;  // NaN: not stable even at the edge
  for (int i = 1;; ++i) {
    const double inside = edge + dir * kStep * (i - 1);
    const double v = dir * (edge + dir * kStep * i - limit) >= 0 ? limit : edge + dir * kStep * i;
    if (!stable(v)) {
      double a = inside, b = v;  // stable at a, not at b
      while (std::abs(b - a) > 1e-4) {
        const double m = 0.5 * (a + b);
        (stable(m) ? a : b) = m;
      }
      out.stable_to = a;
      return out;
    }
    if (v == limit) {
      out.stable_to = limit;
      return out;
    }
  }
}

RobustnessReport ComputeRobustness(const GainSchedule& schedule, const model::LpvModel& bicycle,
                                   const RobustnessOptions& o) {
  if (!(o.period_s > 0) || !(o.sim_duration_s > 0) || !(o.fall_angle_deg > 0)) {
    throw std::invalid_argument("robustness: period, simulation length and fall angle must be positive");
  }
  for (const double th : o.thetas) {
    if (!(th > 0 && th <= 1)) throw std::invalid_argument("robustness: every θ must be in (0, 1]");
  }
  RobustnessReport out;
  out.period_s = o.period_s;
  out.actuator_limit = o.actuator_limit > 0 ? o.actuator_limit : schedule.design.actuator_limit;
  for (const double v : o.speeds) {
    if (v < schedule.certified_range[0] - 1e-12 || v > schedule.certified_range[1] + 1e-12) continue;
    out.speeds.push_back(RobustnessAt(schedule, bicycle, v, o));
  }
  const double lo = schedule.certified_range[0], hi = schedule.certified_range[1];
  if (hi > lo) {
    out.below = ClampedStability(schedule, bicycle, lo, 0.0, o.period_s);
    out.above = ClampedStability(schedule, bicycle, hi, 3.0 * hi, o.period_s);
  }
  return out;
}

namespace {

nlohmann::ordered_json Num(double x) {
  return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr);
}

}  // namespace

namespace {

// {below, above}; null for a schedule certified nowhere; stable_*_to null where the loop is
// not stable even at the edge.
nlohmann::ordered_json OutsideRangeJson(const RobustnessReport& report) {
  if (!(report.above.edge > 0)) return nullptr;
  return {{"below", {{"edge", report.below.edge}, {"stable_down_to", Num(report.below.stable_to)},
                     {"scanned_to", report.below.scanned_to}}},
          {"above", {{"edge", report.above.edge}, {"stable_up_to", Num(report.above.stable_to)},
                     {"scanned_to", report.above.scanned_to}}}};
}

}  // namespace

nlohmann::ordered_json RobustnessToJson(const RobustnessReport& report) {
  nlohmann::ordered_json speeds = nlohmann::ordered_json::array();
  auto terms = [](const SpeedRobustness& s) {
    nlohmann::ordered_json t = nlohmann::ordered_json::object();
    for (int i = 0; i < model::kModelTerms; ++i) {
      t[model::ToString(static_cast<model::ModelTerm>(i))] = {{"lo", s.model_terms[i].lo},
                                                              {"hi", Num(s.model_terms[i].hi)}};
    }
    return t;
  };
  auto db = [](double k) { return k > 0 ? Num(20 * std::log10(k)) : nlohmann::ordered_json(nullptr); };
  for (const auto& s : report.speeds) {
    speeds.push_back(
        {{"v", s.v},
         {"stable", s.stable},
         {"spectral_radius", s.spectral_radius},
         {"speed_error",
          {{"r_min", s.speed_scale.lo},
           {"r_max", Num(s.speed_scale.hi)},
           {"tolerated", s.tolerated_speed_error},
           {"continuous", {{"r_min", s.speed_scale_continuous.lo}, {"r_max", Num(s.speed_scale_continuous.hi)}}}}},
         {"gain_margin",
          {{"lower", s.gain.lo}, {"upper", Num(s.gain.hi)}, {"lower_db", db(s.gain.lo)}, {"upper_db", db(s.gain.hi)}}},
         {"disk_margin",
          {{"alpha", s.disk_alpha},
           {"frequency_rad_s", s.disk_frequency},
           {"gain", {s.disk_gain.lo, Num(s.disk_gain.hi)}},
           {"phase_deg", s.disk_phase_deg}}},
         {"recoverable_roll_deg",
          {{"bound", s.roll_bound_deg}, {"bound_theta", s.roll_bound_theta}, {"simulated", s.roll_simulated_deg}}},
         {"model_terms", terms(s)},
         {"roll_offset",
          {{"lean_per_deg", s.offset_lean_per_deg},
           {"steer_per_deg", s.offset_steer_per_deg},
           {"torque_Nm_per_deg", s.offset_torque_per_deg},
           {"held_deg", Num(s.offset_held_deg)}}}});
  }
  return {{"period_s", report.period_s},
          {"actuator_limit_Nm", report.actuator_limit},
          {"loop", "sampled (zero-order hold), frozen speed, u = sat(K(r·v)·x)"},
          {"speeds", speeds},
          {"outside_range", OutsideRangeJson(report)}};
}

namespace {

std::string Upper(double x) {
  std::ostringstream h;
  h << std::fixed << std::setprecision(3);
  if (std::isfinite(x)) h << x; else h << "inf";
  return h.str();
}

// The factor on each model term alone, one line per speed; and the loop beyond the range.
void FormatModelTermsAndEdges(const RobustnessReport& report, std::ostream& os) {
  os << "  model terms, each factor alone (sampled loop stable for); a constant roll offset e in the state:\n"
     << "  v [m/s]  gravity (A0)      damping (A1)      stiffness (A2)    lean per e  offset held\n";
  for (const auto& s : report.speeds) {
    if (!s.stable) continue;
    os << std::setprecision(2) << std::setw(9) << s.v << std::setprecision(3);
    for (const auto t : {model::ModelTerm::kGravity, model::ModelTerm::kDamping, model::ModelTerm::kStiffness}) {
      const FactorRange& f = s.model_terms[static_cast<int>(t)];
      std::ostringstream cell;
      cell << std::fixed << std::setprecision(3) << "[" << f.lo << ", " << Upper(f.hi) << "]";
      os << "  " << std::left << std::setw(16) << cell.str() << std::right;
    }
    std::ostringstream held;  // a linear figure: past 90° it only says "not the limit"
    held << std::fixed << std::setprecision(2);
    if (s.offset_held_deg > 90) held << "> 90"; else held << s.offset_held_deg;
    os << std::setprecision(2) << std::setw(10) << s.offset_lean_per_deg << std::setw(11) << held.str() << "°\n";
  }
  auto edge = [&](const ClampedSpeeds& c, const char* side, const char* dir, const char* all) {
    os << std::setprecision(3) << "  " << side << " " << c.edge << " m/s the gains stay K(" << c.edge << "): ";
    if (std::isnan(c.stable_to)) {
      os << "not stable even at the edge\n";
    } else {
      os << "stable " << dir << " to " << c.stable_to << " m/s" << (c.stable_to == c.scanned_to ? all : "") << "\n";
    }
  };
  if (report.below.edge > 0) edge(report.below, "below", "down", " (and at standstill)");
  if (report.above.edge > 0) edge(report.above, "above", "up", " (as far as scanned)");
}

}  // namespace

std::string FormatRobustness(const RobustnessReport& report) {
  std::ostringstream os;
  os << "robustness (sampled loop, " << report.period_s * 1e3 << " ms, frozen speed, limit "
     << report.actuator_limit << " N·m)\n"
     << "  v [m/s]  speed read r in      gain k in         disk alpha  phase  recoverable roll (bound / sim)\n"
     << std::fixed;
  for (const auto& s : report.speeds) {
    os << std::setprecision(2) << std::setw(9) << s.v;
    if (!s.stable) {
      os << "  UNSTABLE (spectral radius " << std::setprecision(4) << s.spectral_radius << ")\n";
      continue;
    }
    os << std::setprecision(3) << "  [" << s.speed_scale.lo << ", " << Upper(s.speed_scale.hi) << "]"
       << "  [" << s.gain.lo << ", " << Upper(s.gain.hi) << "]" << std::setw(10) << s.disk_alpha
       << std::setprecision(1) << std::setw(7) << s.disk_phase_deg << "°" << std::setprecision(2)
       << std::setw(9) << s.roll_bound_deg << "° / " << s.roll_simulated_deg << "°\n";
  }
  FormatModelTermsAndEdges(report, os);
  return os.str();
}

}  // namespace riderless::gains
