#include "riderless/gains/schedule_check.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/model/analysis.h"

namespace riderless::gains {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// Largest λ of Y^(−1/2)·M·Y^(−1/2) (M symmetrised), with Y = C·Cᵀ: scale-free, in 1/s.
double MaxEigRelative(const Matrix4& m, const Eigen::LLT<Matrix4>& y) {
  const Matrix4 c_inv = y.matrixL().solve(Matrix4::Identity());
  const Matrix4 n = c_inv * (0.5 * (m + m.transpose())) * c_inv.transpose();
  Eigen::SelfAdjointEigenSolver<Matrix4> es(0.5 * (n + n.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues()(3);
}

// Peak |u| of ẋ = (A + BK)x, x(0) = x0, u = Kx, by RK4 over `duration`.
double SimulatePeakTorque(const Matrix4& acl, const RowVector4& k, const Vector4& x0,
                          double duration, double dt) {
  Vector4 x = x0;
  double peak = std::abs(k * x);
  const int steps = static_cast<int>(std::ceil(duration / dt));
  for (int i = 0; i < steps; ++i) {
    const Vector4 k1 = acl * x;
    const Vector4 k2 = acl * (x + 0.5 * dt * k1);
    const Vector4 k3 = acl * (x + 0.5 * dt * k2);
    const Vector4 k4 = acl * (x + dt * k3);
    x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    peak = std::max(peak, std::abs(k * x));
    if (!x.allFinite()) return std::numeric_limits<double>::infinity();
  }
  return peak;
}

std::vector<SpeedRange> Merge(const std::vector<SpeedSample>& samples, bool (*pick)(const SpeedSample&, double),
                              double arg) {
  std::vector<SpeedRange> out;
  bool open = false;
  for (const SpeedSample& s : samples) {
    if (pick(s, arg)) {
      if (!open) out.push_back({s.v, s.v});
      out.back().second = s.v;
      open = true;
    } else {
      open = false;
    }
  }
  return out;
}

// Throws std::invalid_argument for options the check cannot be run with.
void ValidateOptions(const CheckOptions& o) {
  if (o.points_per_interval < 10) {
    throw std::invalid_argument("CheckSchedule: points_per_interval must be >= 10");
  }
  if (!std::isfinite(o.phi0_deg) || !(o.sim_duration_s >= 0) || !(o.sim_step_s > 0)) {
    throw std::invalid_argument("CheckSchedule: phi0, simulation duration and step must be finite");
  }
}

// What every stage of one check reads: the schedule, the bicycle, K(v) as the controller
// evaluates it, the options, B and the initial state x0 = [φ0, 0, 0, 0].
struct CheckContext {
  const GainSchedule& schedule;
  const model::LpvModel& model;
  const GainScheduleEvaluator& eval;
  const CheckOptions& o;
  Vector4 b;
  Vector4 x0;
  const ProofReport& proof;  // no segments when the check runs without the proof
};

// Maxima over the fine grid of x0ᵀY(v)⁻¹x0 and K(v)Y(v)K(v)ᵀ: the Lyapunov torque bound's factors.
struct LyapunovMaxima {
  double max_v0 = 0.0;
  double max_kyk = 0.0;
};

// An empty report naming what is checked against, its extremes primed for the sweep.
CheckReport StartReport(const GainSchedule& schedule, const CheckOptions& o) {
  CheckReport rep;
  rep.zeta = schedule.design.zeta;
  rep.disk_radius = schedule.design.disk_radius;
  rep.rho = schedule.design.rho;
  rep.phi0_deg = o.phi0_deg;
  rep.actuator_limit = schedule.design.actuator_limit;
  rep.worst_damping = std::numeric_limits<double>::infinity();
  rep.max_rate_eig = -std::numeric_limits<double>::infinity();
  rep.min_unstable_pbh = std::numeric_limits<double>::infinity();
  return rep;
}

// Fine grid: points_per_interval points in every design interval, plus the last speed.
std::vector<std::pair<double, int>> FineGrid(const std::vector<double>& grid,
                                             int points_per_interval) {
  const int n = static_cast<int>(grid.size());
  std::vector<std::pair<double, int>> fine;  // (v, segment; −1 marks an interior grid point)
  for (int j = 0; j + 1 < n; ++j) {
    for (int k = 0; k < points_per_interval; ++k) {
      const double t = static_cast<double>(k) / points_per_interval;
      fine.push_back({grid[j] + t * (grid[j + 1] - grid[j]), k == 0 && j > 0 ? -1 : j});
    }
  }
  fine.push_back({grid.back(), n - 2});
  return fine;
}

// The design segments whose dY/dv applies at fine speed v: `seg`, or both neighbours of an
// interior grid point (`grid_index` advances along the grid as v increases).
std::vector<int> SegmentsAt(const std::vector<double>& grid, double v, int seg, int* grid_index) {
  const int n = static_cast<int>(grid.size());
  std::vector<int> segments;
  if (seg >= 0) {
    segments.push_back(seg);
  } else {
    while (*grid_index + 1 < n && grid[*grid_index + 1] <= v) ++*grid_index;
    segments = {*grid_index - 1, *grid_index};
  }
  return segments;
}

// The poles of the closed loop `acl` against the design region (damping sector ∩ disk): sets
// the damping, modulus, real-part and in_region figures of `s`.
void CheckPoles(const Matrix4& acl, double zeta, double radius, const CheckOptions& o,
                SpeedSample* s) {
  Eigen::EigenSolver<Matrix4> es(acl, false);
  s->min_damping = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> l = es.eigenvalues()(i);
    const double mag = std::abs(l);
    s->max_abs_lambda = std::max(s->max_abs_lambda, mag);
    s->max_real_part = i == 0 ? l.real() : std::max(s->max_real_part, l.real());
    s->min_damping = std::min(s->min_damping, mag > 0 ? -l.real() / mag : 0.0);
  }
  s->in_region = s->min_damping >= zeta - o.damping_tolerance &&
                 s->max_abs_lambda <= radius * (1.0 + o.radius_tolerance);
}

// The largest eigenvalue, relative to Y(v) (`llt`), of `l` = A·Y + B·K̄ + (·)ᵀ ± ρ·dY/dv over
// both signs and the slopes of `segments`: < 0 where the rate condition (8) holds.
double RateMaxEig(const GainSchedule& schedule, const Matrix4& l, const Eigen::LLT<Matrix4>& llt,
                  const std::vector<int>& segments) {
  const auto& grid = schedule.speeds;
  const double rho = schedule.design.rho;
  double rate_max_eig = -std::numeric_limits<double>::infinity();
  for (int sg : segments) {
    const Matrix4 slope = (schedule.Y[sg + 1] - schedule.Y[sg]) / (grid[sg + 1] - grid[sg]);
    rate_max_eig = std::max({rate_max_eig, MaxEigRelative(l + rho * slope, llt),
                             MaxEigRelative(l - rho * slope, llt)});
  }
  return rate_max_eig;
}

// A design for a delay at fine speed v: the sampled loop with the held gains, at every delay
// from 0 to the design's D in 1 ms steps (its region), and the torque for x0.
SpeedSample HeldSampleAt(const CheckContext& c, double v, const Matrix4& a, SpeedSample s) {
  std::array<double, kMaxHeldInputs> held{};
  const int h = c.eval.EvaluateHeldOnGrid(v, &held);  // with K, as EvaluateOnGrid gives it
  const std::vector<double> gains(held.begin(), held.begin() + h);
  const DelayMarginOptions& dm = c.o.delay_margin_options;
  const int steps = static_cast<int>(std::floor(c.schedule.design.delay_ms + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    s.delayed_radius = std::max(s.delayed_radius,
                                DelayedSpectralRadius(a, c.b, s.K, gains, dm.period_s, i * 1e-3));
  }
  s.in_region = s.delayed_radius < 1.0;
  s.rate_ok = true;  // no rate condition is claimed; the region is the sampled loop's
  s.rate_max_eig = -std::numeric_limits<double>::infinity();
  s.worst_unstable_pbh = model::Controllability(c.model, v).worst_unstable_pbh;
  s.initial_torque = std::abs(s.K * c.x0);
  return s;
}

// The closed loop at fine speed v (poles, rate condition (8) over `segments`, controllability,
// |K·x0|); folds x0ᵀY⁻¹x0 and K·Y·Kᵀ at v into `maxima`.
SpeedSample SampleAt(const CheckContext& c, double v, const std::vector<int>& segments,
                     LyapunovMaxima* maxima) {
  SpeedSample s;
  s.v = v;
  const GainAt g = c.eval.EvaluateOnGrid(v);
  s.K = g.K;
  const Matrix4 a = c.model.A(v);
  const Matrix4 acl = a + c.b * s.K;
  CheckPoles(acl, c.schedule.design.zeta, c.schedule.design.disk_radius, c.o, &s);
  if (c.eval.held_count() > 0) return HeldSampleAt(c, v, a, s);

  // Rate condition (8) with the interpolated Y(v), K̄(v).
  Matrix4 y;
  RowVector4 kbar;
  c.eval.Interpolants(v, &y, &kbar);
  const Matrix4 m = a * y + c.b * kbar;
  const Matrix4 l = m + m.transpose();
  const Eigen::LLT<Matrix4> llt(y);
  s.rate_max_eig = RateMaxEig(c.schedule, l, llt, segments);
  s.rate_ok = s.rate_max_eig < 0.0;

  if (!c.proof.segments.empty()) {
    s.proved = std::any_of(segments.begin(), segments.end(),
                           [&](int j) { return c.proof.segments[j].proved; });
  }

  const model::ControllabilityReport ctrl = model::Controllability(c.model, v);
  s.worst_unstable_pbh = ctrl.worst_unstable_pbh;

  // Torque figures.
  s.initial_torque = std::abs(s.K * c.x0);
  maxima->max_v0 = std::max(maxima->max_v0, c.x0.dot(llt.solve(c.x0)));
  maxima->max_kyk = std::max(maxima->max_kyk, (s.K * y * s.K.transpose())(0, 0));
  return s;
}

// The larger (KeepMax) or smaller (KeepMin) of a figure so far, with the speed it came at.
void KeepMax(double x, double v, double* best, double* best_v) {
  if (x > *best) {
    *best = x;
    *best_v = v;
  }
}
void KeepMin(double x, double v, double* best, double* best_v) {
  if (x < *best) {
    *best = x;
    *best_v = v;
  }
}

// Folds one fine speed into the report's extremes and where they occur; call it before `s`
// is appended to rep->samples.
void RecordExtremes(const SpeedSample& s, CheckReport* rep) {
  KeepMax(s.initial_torque, s.v, &rep->initial_torque, &rep->initial_torque_v);
  KeepMin(s.min_damping, s.v, &rep->worst_damping, &rep->worst_damping_v);
  KeepMax(s.max_abs_lambda, s.v, &rep->max_abs_lambda, &rep->max_abs_lambda_v);
  if (rep->samples.empty()) {  // the real part starts from the first sample, not from 0
    rep->max_real_part = s.max_real_part;
    rep->max_real_part_v = s.v;
  } else {
    KeepMax(s.max_real_part, s.v, &rep->max_real_part, &rep->max_real_part_v);
  }
  KeepMax(s.rate_max_eig, s.v, &rep->max_rate_eig, &rep->max_rate_eig_v);
  KeepMin(s.worst_unstable_pbh, s.v, &rep->min_unstable_pbh, &rep->min_unstable_pbh_v);
  KeepMax(s.delayed_radius, s.v, &rep->max_delayed_radius, &rep->max_delayed_radius_v);
}

// The dense-grid sweep: samples every fine speed into `rep` (samples, extremes, failing
// segments) and returns the maxima behind the Lyapunov torque bound.
LyapunovMaxima SweepFineGrid(const CheckContext& c, CheckReport* rep) {
  const std::vector<std::pair<double, int>> fine =
      FineGrid(c.schedule.speeds, c.o.points_per_interval);
  LyapunovMaxima maxima;
  int grid_index = 0;
  for (const auto& [v, seg] : fine) {
    const std::vector<int> segments = SegmentsAt(c.schedule.speeds, v, seg, &grid_index);
    const SpeedSample s = SampleAt(c, v, segments, &maxima);
    RecordExtremes(s, rep);
    if (!s.passed()) {
      if (seg >= 0) {
        rep->failing_segments.push_back(seg);
      } else {
        rep->failing_segments.push_back(segments[0]);
        rep->failing_segments.push_back(segments[1]);
      }
    }
    rep->samples.push_back(s);
  }
  return maxima;
}

// The verdict from the sampled fine grid: failing segments and speeds, passed, the torque and
// controllability ranges, the certified range and the Lyapunov torque bound.
void AssembleVerdict(const CheckOptions& o, const LyapunovMaxima& maxima, CheckReport* rep) {
  std::sort(rep->failing_segments.begin(), rep->failing_segments.end());
  rep->failing_segments.erase(
      std::unique(rep->failing_segments.begin(), rep->failing_segments.end()),
      rep->failing_segments.end());
  rep->rate_ok = rep->max_rate_eig < 0.0;
  rep->failing = Merge(rep->samples, [](const SpeedSample& s, double) { return !s.passed(); }, 0.0);
  rep->passed = rep->failing.empty();
  rep->torque_within_limit = Merge(
      rep->samples, [](const SpeedSample& s, double t) { return s.initial_torque <= t; },
      rep->actuator_limit);
  rep->weak_control = Merge(
      rep->samples, [](const SpeedSample& s, double t) { return s.worst_unstable_pbh < t; },
      o.pbh_threshold);
  // Unproved segments: failing, and outside the certified range.
  for (const SegmentProof& sp : rep->proof.segments) {
    if (!sp.proved) rep->failing_segments.push_back(sp.segment);
  }
  rep->unproved = UnprovedRanges(rep->proof);
  std::sort(rep->failing_segments.begin(), rep->failing_segments.end());
  rep->failing_segments.erase(
      std::unique(rep->failing_segments.begin(), rep->failing_segments.end()),
      rep->failing_segments.end());
  rep->passed = rep->passed && (!o.prove || rep->proof.proved);
  const auto passing = Merge(
      rep->samples, [](const SpeedSample& s, double) { return s.passed() && s.proved; }, 0.0);
  rep->certified = {kNaN, kNaN};
  double best = -1.0;
  for (const SpeedRange& r : passing) {
    if (r.second - r.first > best) {
      best = r.second - r.first;
      rep->certified = r;
    }
  }
  rep->lyapunov_torque_bound = std::sqrt(maxima.max_v0 * maxima.max_kyk);
}

// Locate the weakest controllability more precisely than the fine grid: golden-section
// search for the minimum of the PBH measure between the neighbours of the worst sample.
void RefineWeakestControl(const model::LpvModel& model, const CheckOptions& o, CheckReport* rep) {
  if (std::isfinite(rep->min_unstable_pbh)) {
    size_t k = 0;
    while (k + 1 < rep->samples.size() && rep->samples[k].v != rep->min_unstable_pbh_v) ++k;
    double a = rep->samples[k > 0 ? k - 1 : k].v;
    double c = rep->samples[k + 1 < rep->samples.size() ? k + 1 : k].v;
    auto pbh = [&](double v) { return model::Controllability(model, v).worst_unstable_pbh; };
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int it = 0; it < 60 && c - a > 1e-9; ++it) {
      const double x1 = c - g * (c - a), x2 = a + g * (c - a);
      if (pbh(x1) < pbh(x2)) {
        c = x2;
      } else {
        a = x1;
      }
    }
    const double v = 0.5 * (a + c);
    if (const double p = pbh(v); p < rep->min_unstable_pbh) {
      rep->min_unstable_pbh = p;
      rep->min_unstable_pbh_v = v;
      if (p < o.pbh_threshold && rep->weak_control.empty()) rep->weak_control.push_back({v, v});
    }
  }
}

// Frozen-speed runs from x0 at every design grid speed (at most ~200 of them).
void SimulateFrozenSpeeds(const CheckContext& c, CheckReport* rep) {
  const auto& grid = c.schedule.speeds;
  const int n = static_cast<int>(grid.size());
  const int stride = std::max(1, n / 200);
  for (int j = 0; j < n; j += stride) {
    const GainAt g = c.eval.EvaluateOnGrid(grid[j]);
    const double peak = SimulatePeakTorque(c.model.A(grid[j]) + c.b * g.K, g.K, c.x0,
                                           c.o.sim_duration_s, c.o.sim_step_s);
    if (peak > rep->simulated_peak_torque) {
      rep->simulated_peak_torque = peak;
      rep->simulated_peak_v = grid[j];
    }
  }
}

}  // namespace

CheckReport CheckSchedule(const GainSchedule& schedule, const model::LpvModel& model,
                          const CheckOptions& options) {
  ValidateOptions(options);
  // A design for a delay is judged by its sampled loop; the proof is of the paper's LMIs.
  CheckOptions o = options;
  if (!schedule.held.empty()) o.prove = false;
  const GainScheduleEvaluator eval(schedule);
  CheckReport rep = StartReport(schedule, o);
  rep.design_delay_ms = schedule.held.empty() ? 0.0 : schedule.design.delay_ms;
  if (o.prove) rep.proof = ProveSchedule(schedule, model, o.proof);
  const CheckContext c{schedule, model, eval, o, model.B(),
                       Vector4(o.phi0_deg * kPi / 180.0, 0.0, 0.0, 0.0), rep.proof};
  const LyapunovMaxima maxima = SweepFineGrid(c, &rep);
  AssembleVerdict(o, maxima, &rep);
  RefineWeakestControl(model, o, &rep);
  if (schedule.held.empty()) SimulateFrozenSpeeds(c, &rep);  // the continuous loop's torque
  if (o.delay_margin) {
    rep.delay_margin_options = o.delay_margin_options;
    rep.delay_margin_options.phi0_deg = o.phi0_deg;  // the check's worst initial state
    rep.delay_margin = ScheduleDelayMargin(schedule, model, rep.delay_margin_options);
  }
  return rep;
}

std::string FormatRanges(const std::vector<SpeedRange>& ranges) {
  if (ranges.empty()) return "none";
  std::ostringstream os;
  os << std::fixed << std::setprecision(3);
  for (size_t i = 0; i < ranges.size(); ++i) {
    os << (i ? ", " : "") << "[" << ranges[i].first << ", " << ranges[i].second << "]";
  }
  os << " m/s";
  return os.str();
}

namespace {

// A design for a delay: what it is judged by (the sampled loop with its held gains at every
// delay in [0, D]); the continuous region, the rate condition and the proof are not its claims.
std::string FormatHeldCheckReport(const CheckReport& r) {
  std::ostringstream os;
  os << std::setprecision(4);
  const double lo = r.samples.empty() ? 0.0 : r.samples.front().v;
  const double hi = r.samples.empty() ? 0.0 : r.samples.back().v;
  os << "sampled loop u = K(v) x + held gains on the commands in flight, at " << r.samples.size()
     << " speeds in [" << lo << ", " << hi << "] m/s and every command delay in [0, "
     << r.design_delay_ms << "] ms (1 ms steps)\n";
  os << "  largest spectral radius  " << r.max_delayed_radius << " at v = " << r.max_delayed_radius_v
     << " m/s (< 1: stable at every delay)\n";
  os << "  torque for phi0 = " << r.phi0_deg << " deg: initial |K x0| <= " << r.initial_torque
     << " N·m (v = " << r.initial_torque_v << "); actuator limit " << r.actuator_limit
     << " N·m\n";
  os << "  inside design region  " << (r.failing.empty() ? "yes, at every checked speed" : "NO")
     << "\n  failing speeds        " << FormatRanges(r.failing) << "\n";
  os << "  certified range       "
     << (std::isnan(r.certified.first) ? std::string("none") : FormatRanges({r.certified})) << "\n";
  os << FormatDelayMargin(r.delay_margin, r.delay_margin_options);
  return os.str();
}

}  // namespace

std::string FormatCheckReport(const CheckReport& r, bool per_speed) {
  std::ostringstream os;
  os << std::setprecision(4);
  const double lo = r.samples.empty() ? 0.0 : r.samples.front().v;
  const double hi = r.samples.empty() ? 0.0 : r.samples.back().v;
  if (r.design_delay_ms > 0) return FormatHeldCheckReport(r);
  os << "closed loop A(v) + B K(v) at " << r.samples.size() << " speeds in [" << lo << ", " << hi
     << "] m/s (design region: damping >= " << r.zeta << ", |lambda| <= " << r.disk_radius
     << " rad/s, |dv/dt| <= " << r.rho << " m/s^2)\n";
  os << "  worst damping ratio   " << r.worst_damping << " at v = " << r.worst_damping_v << " m/s\n";
  os << "  largest |lambda|      " << r.max_abs_lambda << " rad/s at v = " << r.max_abs_lambda_v
     << " m/s\n";
  os << "  largest real part     " << r.max_real_part << " 1/s at v = " << r.max_real_part_v
     << " m/s\n";
  os << "  rate condition (8)    " << (r.rate_ok ? "holds" : "FAILS")
     << " between grid points: max eigenvalue of Y^-1/2 (AY + BKbar + (.)^T +- rho dY/dv) Y^-1/2 = "
     << r.max_rate_eig << " 1/s at v = " << r.max_rate_eig_v << " m/s (< 0 holds; -2x the decay rate)\n";
  os << "  torque for phi0 = " << r.phi0_deg << " deg: initial |K x0| <= " << r.initial_torque
     << " N·m (v = " << r.initial_torque_v << "), frozen-speed simulated peak "
     << r.simulated_peak_torque << " N·m (v = " << r.simulated_peak_v
     << "), Lyapunov bound for any |dv/dt| <= rho: " << r.lyapunov_torque_bound
     << " N·m; actuator limit " << r.actuator_limit << " N·m"
     << "\n                        |K x0| within the limit at " << FormatRanges(r.torque_within_limit)
     << "\n";
  os << "  controllability       smallest PBH measure of an unstable open-loop mode "
     << r.min_unstable_pbh << " at v = " << r.min_unstable_pbh_v
     << " m/s; steering loses control of an unstable mode at: " << FormatRanges(r.weak_control)
     << "\n";
  if (r.proof.segments.empty()) {
    os << "  proof between grid points  not run\n";
  } else {
    os << FormatProofReport(r.proof);
  }
  os << std::setprecision(4);
  os << "  inside design region  " << (r.failing.empty() ? "yes, at every checked speed" : "NO")
     << "\n  failing speeds        " << FormatRanges(r.failing) << "\n";
  if (std::isnan(r.certified.first)) {
    os << "  certified range       none\n";
  } else {
    os << "  certified range       " << FormatRanges({r.certified}) << "\n";
  }
  os << FormatDelayMargin(r.delay_margin, r.delay_margin_options);
  if (per_speed && !r.passed) {
    os << "  v [m/s]   damping   |lambda|   max Re    rate eig\n";
    for (const SpeedSample& s : r.samples) {
      if (s.passed()) continue;
      os << "  " << std::setw(7) << s.v << "  " << std::setw(8) << s.min_damping << "  "
         << std::setw(8) << s.max_abs_lambda << "  " << std::setw(8) << s.max_real_part << "  "
         << std::setw(9) << s.rate_max_eig << "\n";
    }
  }
  return os.str();
}

}  // namespace riderless::gains
