#include "riderless/gains/lmi_synthesis.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <limits>
#include <sstream>
#include <utility>

#include "riderless/model/analysis.h"

#include <Eigen/Cholesky>

namespace riderless::gains {
namespace {

using Eigen::MatrixXd;

void Progress(const SynthesisOptions& o, const std::string& line) {
  if (o.progress) o.progress(line);
}

void ValidateOptions(const SynthesisOptions& o) {
  auto bad = [](const std::string& what) { throw std::invalid_argument(what); };
  if (!std::isfinite(o.v_min) || o.v_min < 0) bad("v-min must be a finite number >= 0 m/s");
  if (!std::isfinite(o.v_max) || !(o.v_max > o.v_min)) bad("v-max must be finite and above v-min");
  if (o.grid_intervals < 1 || o.grid_intervals > 100000) bad("grid must be an integer in [1, 100000]");
  if (!std::isfinite(o.rho) || o.rho < 0) bad("rho must be a finite number >= 0 m/s^2");
  if (!std::isfinite(o.zeta) || !(o.zeta > 0 && o.zeta < 1)) bad("zeta must be in (0, 1)");
  if (!std::isfinite(o.omega_n) || !(o.omega_n > 0)) bad("omega-n must be a finite number > 0 rad/s");
  if (o.disk_radius && (!std::isfinite(*o.disk_radius) || !(*o.disk_radius > 0))) {
    bad("disk-radius must be a finite number > 0 rad/s");
  }
  if (!std::isfinite(o.actuator_limit) || !(o.actuator_limit > 0)) {
    bad("actuator-limit must be a finite number > 0 N·m");
  }
  if (!std::isfinite(o.margin) || o.margin < 0) bad("margin must be a finite number >= 0");
  if (!std::isfinite(o.y_max) || !(o.y_max > 1 || o.y_max == 0)) {
    bad("y-max must be a finite number > 1 (or 0: no bound)");
  }
  if (!std::isfinite(o.decay_rate) || o.decay_rate < 0) bad("decay-rate must be >= 0 1/s");
  if (!(o.speed_error >= 0 && o.speed_error < 0.5)) bad("speed-error must be in [0, 0.5)");
  if (o.speed_error_points < 2 || o.speed_error_points > 50) bad("speed-error points must be in [2, 50]");
  for (const double w : o.model_box.half_width) {
    if (!(w >= 0 && w < model::kMaxModelBoxHalfWidth)) bad("every model-box half-width must be in [0, 0.5)");
  }
  if (!std::isfinite(o.trace_weight) || o.trace_weight < 0) bad("trace-weight must be >= 0");
  if (!std::isfinite(o.state_scale) || !(o.state_scale > 0)) bad("state-scale must be > 0");
  if (o.max_refinements < 0) bad("max-refinements must be >= 0");
  if (o.check.points_per_interval < 10) bad("the check needs >= 10 points per design interval");
}

// M + Mᵀ, M = Ã(v)Y + B̃K̄, at the true speeds v a schedule read at v̂ may meet: v̂ alone, or
// `speed_error_points` speeds over [v̂/(1+ε), v̂/(1−ε)] (issue 29, SynthesisOptions::speed_error);
// for each model in `models` (the nominal one, or the vertices of SynthesisOptions::model_box).
std::vector<AffineMatrix> RobustRateTerms(const std::vector<model::LpvModel>& models, double v_hat,
                                          const AffineMatrix& y, const AffineMatrix& kbar,
                                          const MatrixXd& t_inv, const MatrixXd& t_mat,
                                          const SynthesisOptions& o) {
  std::vector<AffineMatrix> out;
  const int n = o.speed_error > 0 ? o.speed_error_points : 1;
  for (const model::LpvModel& model : models) {
    const MatrixXd b = t_inv * model.B();
    for (int i = 0; i < n; ++i) {
      const double lo = v_hat / (1.0 + o.speed_error), hi = v_hat / (1.0 - o.speed_error);
      const double v = n == 1 ? v_hat : lo + (hi - lo) * i / (n - 1);
      const AffineMatrix m = t_inv * model.A(v) * t_mat * y + b * kbar;
      out.push_back(m + m.transpose());
    }
  }
  return out;
}

AffineMatrix SymmetricVariable(int first) {
  AffineMatrix y(4, 4);
  int t = 0;
  for (int i = 0; i < 4; ++i) {
    for (int k = i; k < 4; ++k, ++t) {
      MatrixXd e = MatrixXd::Zero(4, 4);
      e(i, k) = e(k, i) = 1.0;
      y = y + AffineMatrix::Variable(first + t, e);
    }
  }
  return y;
}

AffineMatrix RowVariable(int first) {
  AffineMatrix k(1, 4);
  for (int i = 0; i < 4; ++i) {
    MatrixXd e = MatrixXd::Zero(1, 4);
    e(0, i) = 1.0;
    k = k + AffineMatrix::Variable(first + i, e);
  }
  return k;
}

std::string Join(const std::vector<LmiFamily>& families) {
  std::string s;
  for (size_t i = 0; i < families.size(); ++i) {
    s += (i ? (i + 1 == families.size() ? " and " : ", ") : "") + std::string(ToString(families[i]));
  }
  return s;
}

std::string Advice(LmiFamily f) {
  switch (f) {
    case LmiFamily::kRate:
      return "lower --rho (slower speed changes), lower --decay-rate, or narrow the speed range";
    case LmiFamily::kDisk: return "raise --omega-n (a larger pole disk; more torque)";
    case LmiFamily::kSector: return "lower --zeta (less damping)";
    case LmiFamily::kYBound: return "raise --y-max";
    case LmiFamily::kPositivity: return "check the model";
    case LmiFamily::kObjective: return "check the model";
  }
  return "";
}

SolveRecord SolveOnce(const LmiProblem& p, const SdpSolver& solver, const SynthesisOptions& o,
                      const StepTime& build, std::vector<double>* x) {
  SdpSolverOptions so;
  so.verbose = o.verbose_solver;
  SolveRecord r;
  r.grid_points = static_cast<int>(p.speeds.size());
  r.unknowns = p.sdp.num_variables();
  r.blocks = p.sdp.num_blocks();
  r.solver = solver.name();
  r.build = build;
  r.solution = solver.Solve(p.sdp, so);
  *x = std::move(r.solution.x);
  r.solution.x.clear();
  const Stopwatch verify;
  if (static_cast<int>(x->size()) == p.sdp.num_variables()) {
    const auto mins = p.sdp.BlockMinEigenvalues(*x);
    r.worst_block_violation = -*std::min_element(mins.begin(), mins.end());
  }
  r.verify = verify.Elapsed();
  return r;
}

// A solution is usable if the solver says optimal or stopped early (CSDP's "partial
// success", SDPA's "pFEAS"), and every LMI holds to within half the margin ε: the margin
// blocks then still hold strictly (⪯ −ε/2·I) and Y ⪰ (1 − ε/2)·I stays positive definite.
bool Usable(const SolveRecord& r, double margin) {
  const bool status_ok = r.solution.status == SdpStatus::kOptimal ||
                         r.solution.status == SdpStatus::kFeasible ||
                         r.solution.status == SdpStatus::kNotConverged;
  return status_ok && r.worst_block_violation <= 0.5 * margin;
}

// The speed in the range where the steering torque has the least grip on an unstable mode.
std::pair<double, double> WeakestControl(const model::LpvModel& model, double lo, double hi) {
  std::pair<double, double> worst{lo, std::numeric_limits<double>::infinity()};
  const int n = 2000;
  for (int i = 0; i <= n; ++i) {
    const double v = lo + (hi - lo) * i / n;
    const double p = model::Controllability(model, v).worst_unstable_pbh;
    if (p < worst.second) worst = {v, p};
  }
  return worst;
}

[[noreturn]] void DiagnoseInfeasible(const model::LpvModel& model,
                                     const std::vector<double>& speeds, const SynthesisOptions& o,
                                     const SdpSolver& solver, const SolveRecord& failed) {
  Progress(o, std::string(ToString(failed.solution.status)) + " (" +
                  failed.solution.native_status +
                  "); relaxing each constraint family in turn to find the one that fails");
  std::vector<LmiFamily> culprits;
  std::vector<LmiFamily> families{LmiFamily::kRate, LmiFamily::kDisk, LmiFamily::kSector};
  if (o.y_max > 0) families.push_back(LmiFamily::kYBound);
  for (LmiFamily f : families) {
    const LmiProblem p = BuildLmiProblem(model, speeds, o, {f});
    std::vector<double> x;
    const SolveRecord r = SolveOnce(p, solver, o, {}, &x);
    const bool ok = Usable(r, o.margin);
    Progress(o, std::string("  without ") + ToString(f) + ": " + (ok ? "solvable" : "still fails") +
                    " (" + r.solution.native_status + ")");
    if (ok) culprits.push_back(f);
  }
  std::ostringstream os;
  const double r = o.disk_radius.value_or(PaperDiskRadius(o.omega_n, o.zeta));
  os << "no gain schedule satisfies the LMIs (7)-(10) for v in [" << o.v_min << ", " << o.v_max
     << "] m/s, rho = " << o.rho << " m/s^2, zeta = " << o.zeta << ", disk radius " << r
     << " rad/s (omega_n = " << o.omega_n << "), decay rate " << o.decay_rate << " 1/s; "
     << solver.name() << ": " << ToString(failed.solution.status) << " ("
     << failed.solution.native_status << "), worst LMI violation "
     << failed.worst_block_violation << ". ";
  if (culprits.empty()) {
    os << "No single family is to blame: it still fails with each of";
    for (LmiFamily f : families) os << " " << ToString(f);
    os << " left out in turn.";
  } else {
    os << "The failing constraint famil" << (culprits.size() > 1 ? "ies" : "y") << ": "
       << Join(culprits) << " (the problem becomes solvable when "
       << (culprits.size() > 1 ? "any one of them is" : "it is") << " left out). To fix it: ";
    for (size_t i = 0; i < culprits.size(); ++i) os << (i ? "; or " : "") << Advice(culprits[i]);
    os << ".";
  }
  const auto [v_weak, pbh] = WeakestControl(model, o.v_min, o.v_max);
  if (pbh < 1e-2) {
    os << " Note: at v = " << v_weak << " m/s the steering torque has almost no grip on an "
       << "unstable mode of the bicycle (scaled PBH measure " << pbh
       << "; 0 = uncontrollable), so no gain can move that pole there; raise --v-min above "
          "the speeds where this measure is small.";
  }
  if (failed.solution.status == SdpStatus::kInfeasible || !culprits.empty()) {
    throw InfeasibleDesign(os.str(), culprits);
  }
  throw SolverFailure(os.str());
}

// The objective: the speed-average (trapezoid weights) of t_j + μ·tr(Ỹ_j).
void SetObjective(const std::vector<double>& speeds, const SynthesisOptions& o, LmiProblem* p) {
  const int n = static_cast<int>(speeds.size());
  const double span = speeds.back() - speeds.front();
  for (int j = 0; j < n; ++j) {
    const double left = j > 0 ? speeds[j] - speeds[j - 1] : 0.0;
    const double right = j + 1 < n ? speeds[j + 1] - speeds[j] : 0.0;
    const double w = 0.5 * (left + right) / span;
    p->sdp.SetObjective(p->t_var[j], w);
    if (o.trace_weight > 0) {
      for (int d : {0, 4, 7, 9}) p->sdp.SetObjective(p->y_first[j] + d, w * o.trace_weight);
    }
  }
}

// The blossom of A(v) = A0 + A1 v + A2 v² at (a, b): the middle Bernstein coefficient of A
// on [a, b].
MatrixXd BlossomA(const model::LpvModel& model, double a, double b) {
  return model.A0() + model.A1() * (0.5 * (a + b)) + model.A2() * (a * b);
}

// One segment's data for its interior Bernstein coefficients: Ã at both ends and its
// blossom, B̃, and the unknowns Ỹ, K̃̄ at both ends with the segment's slope of Ỹ.
struct SegmentLmi {
  MatrixXd a0, am, a1, b;
  const AffineMatrix &y0, &y1, &k0, &k1, &slope;
};

// (8), (9), (10) for the coefficients k = 1, 2 of the segment's cubic (lmi_synthesis.h).
template <typename Add>
void AddInteriorCoefficients(const SegmentLmi& g, const SynthesisOptions& o, double r, Add add) {
  const double s = std::sqrt(1.0 - o.zeta * o.zeta), c = o.zeta, third = 1.0 / 3.0;
  const MatrixXd i4 = MatrixXd::Identity(4, 4), i8 = MatrixXd::Identity(8, 8);
  const AffineMatrix m1 = (g.am * g.y0 * 2.0 + g.a0 * g.y1 + g.b * (g.k0 * 2.0 + g.k1)) * third;
  const AffineMatrix m2 = (g.a1 * g.y0 + g.am * g.y1 * 2.0 + g.b * (g.k0 + g.k1 * 2.0)) * third;
  const AffineMatrix y1 = (g.y0 * 2.0 + g.y1) * third;
  const AffineMatrix y2 = (g.y0 + g.y1 * 2.0) * third;
  for (const auto& [m, y] : {std::pair{m1, y1}, std::pair{m2, y2}}) {
    const AffineMatrix mt = m.transpose();
    const AffineMatrix l = m + mt;
    const AffineMatrix decay = y * (2.0 * o.decay_rate) + AffineMatrix::Constant(o.margin * i4);
    add(l + g.slope * o.rho + decay, -1, LmiFamily::kRate);
    if (o.rho > 0) add(l - g.slope * o.rho + decay, -1, LmiFamily::kRate);
    add(AffineMatrix::Blocks(y * -r, m, mt, y * -r) + AffineMatrix::Constant(o.margin * i8), -1,
        LmiFamily::kDisk);
    add(AffineMatrix::Blocks(l * s, (m - mt) * c, (mt - m) * c, l * s) +
            AffineMatrix::Constant(o.margin * i8),
        -1, LmiFamily::kSector);
  }
}

}  // namespace

double PaperDiskRadius(double omega_n, double zeta) { return omega_n / std::sqrt(1.0 - zeta * zeta); }

const char* ToString(LmiFamily family) {
  switch (family) {
    case LmiFamily::kRate: return "rate (8)";
    case LmiFamily::kDisk: return "disk (9)";
    case LmiFamily::kSector: return "sector (10)";
    case LmiFamily::kYBound: return "y-bound";
    case LmiFamily::kPositivity: return "positivity (7)";
    case LmiFamily::kObjective: return "objective";
  }
  return "?";
}

LmiProblem BuildLmiProblem(const model::LpvModel& model, const std::vector<double>& speeds,
                           const SynthesisOptions& o, const std::vector<LmiFamily>& omit) {
  ValidateOptions(o);
  const int n = static_cast<int>(speeds.size());
  if (n < 2) throw std::invalid_argument("BuildLmiProblem: need at least 2 grid speeds");
  for (int j = 1; j < n; ++j) {
    if (!(speeds[j] > speeds[j - 1])) {
      throw std::invalid_argument("BuildLmiProblem: grid speeds must increase strictly");
    }
  }
  const std::set<LmiFamily> skip(omit.begin(), omit.end());
  const double r = o.disk_radius.value_or(PaperDiskRadius(o.omega_n, o.zeta));
  const double s = std::sqrt(1.0 - o.zeta * o.zeta);
  const double c = o.zeta;
  const double eps = o.margin;

  LmiProblem p;
  p.speeds = speeds;
  p.state_scale = o.state_scale;
  int tags[6];
  for (LmiFamily f : {LmiFamily::kRate, LmiFamily::kDisk, LmiFamily::kSector, LmiFamily::kYBound,
                      LmiFamily::kPositivity, LmiFamily::kObjective}) {
    tags[static_cast<int>(f)] = p.sdp.AddFamily(ToString(f));
  }
  auto add = [&](const AffineMatrix& m, int sense, LmiFamily f) {
    if (skip.count(f)) return;
    p.sdp.AddLmi(m, sense, tags[static_cast<int>(f)]);
    p.block_family.push_back(f);
  };

  std::vector<AffineMatrix> y, kbar;
  for (int j = 0; j < n; ++j) {
    p.y_first.push_back(p.sdp.AddVariables(10));
    p.kbar_first.push_back(p.sdp.AddVariables(4));
    p.t_var.push_back(p.sdp.AddVariables(1));
    y.push_back(SymmetricVariable(p.y_first.back()));
    kbar.push_back(RowVariable(p.kbar_first.back()));
  }
  SetObjective(speeds, o, &p);

  const MatrixXd i4 = MatrixXd::Identity(4, 4);
  const MatrixXd i8 = MatrixXd::Identity(8, 8);
  // Scaled state x̃ = T⁻¹x: Ã = T⁻¹AT, B̃ = T⁻¹B.
  const Eigen::Vector4d tdiag(1.0, 1.0, o.state_scale, o.state_scale);
  const MatrixXd t_inv = tdiag.cwiseInverse().asDiagonal();
  const MatrixXd t_mat = tdiag.asDiagonal();
  const MatrixXd b = t_inv * model.B();
  const std::vector<model::LpvModel> vertices = model::ModelBoxVertices(model, o.model_box);
  // Per grid point, the LMIs in Y_j and K̄_j alone; then per segment the rate LMIs, which
  // also hold Y of the next point. Blocks that share their unknowns come one after the other,
  // so that a solver may pack them together (SDPA does, sdpa_solver.cc).
  std::vector<AffineMatrix> m_of, l_of;
  for (int j = 0; j < n; ++j) {
    const MatrixXd a = t_inv * model.A(speeds[j]) * t_mat;
    m_of.push_back(a * y[j] + b * kbar[j]);
    const AffineMatrix& m = m_of.back();
    const AffineMatrix mt = m.transpose();
    l_of.push_back(m + mt);
    const AffineMatrix& l = l_of.back();

    add(y[j] - AffineMatrix::Constant(i4), +1, LmiFamily::kPositivity);
    if (o.y_max > 0) add(AffineMatrix::Constant(o.y_max * i4) - y[j], +1, LmiFamily::kYBound);
    add(AffineMatrix::Blocks(y[j] * -r, m, mt, y[j] * -r) + AffineMatrix::Constant(eps * i8), -1,
        LmiFamily::kDisk);
    add(AffineMatrix::Blocks(l * s, (m - mt) * c, (mt - m) * c, l * s) +
            AffineMatrix::Constant(eps * i8),
        -1, LmiFamily::kSector);
    AffineMatrix t(1, 1);
    t = t + AffineMatrix::Variable(p.t_var[j], MatrixXd::Ones(1, 1));
    add(AffineMatrix::Blocks(t, kbar[j], kbar[j].transpose(), y[j]), +1, LmiFamily::kObjective);
  }
  const AffineMatrix margin4 = AffineMatrix::Constant(eps * i4);
  for (int seg = 0; seg + 1 < n; ++seg) {
    const AffineMatrix slope = (y[seg + 1] - y[seg]) * (1.0 / (speeds[seg + 1] - speeds[seg]));
    // At both ends of the segment: the paper's forward difference at v_seg, and the backward
    // one at v_seg+1 where asked for (and always at the last point, which has no forward one).
    for (int j : {seg, seg + 1}) {
      if (j == seg + 1 && !o.two_sided_rate && j + 1 < n) continue;
      // + 2αY: V = xᵀY⁻¹x decays at least as e^(−2αt), and the strict inequality gets a
      // margin that scales with Y, so that it survives interpolation between grid points.
      const AffineMatrix decay = y[j] * (2.0 * o.decay_rate) + margin4;
      for (const AffineMatrix& l : RobustRateTerms(vertices, speeds[j], y[j], kbar[j], t_inv, t_mat, o)) {
        const double rho = o.rho * (1.0 + o.speed_error);  // |dv̂/dt| = r·|dv/dt|
        add(l + slope * rho + decay, -1, LmiFamily::kRate);
        if (o.rho > 0) add(l - slope * rho + decay, -1, LmiFamily::kRate);
      }
    }
    if (o.segment_conditions) {
      AddInteriorCoefficients(SegmentLmi{t_inv * model.A(speeds[seg]) * t_mat,
                                         t_inv * BlossomA(model, speeds[seg], speeds[seg + 1]) * t_mat,
                                         t_inv * model.A(speeds[seg + 1]) * t_mat, b, y[seg],
                                         y[seg + 1], kbar[seg], kbar[seg + 1], slope},
                              o, r, add);
    }
  }
  return p;
}

void ExtractSolution(const LmiProblem& p, const std::vector<double>& x, std::vector<Matrix4>* y,
                     std::vector<RowVector4>* kbar) {
  const Eigen::Vector4d tdiag(1.0, 1.0, p.state_scale, p.state_scale);
  y->clear();
  kbar->clear();
  for (size_t j = 0; j < p.speeds.size(); ++j) {
    Matrix4 m;
    int t = p.y_first[j] - 1;
    for (int i = 0; i < 4; ++i) {
      for (int k = i; k < 4; ++k, ++t) m(i, k) = m(k, i) = x.at(t);
    }
    y->push_back(tdiag.asDiagonal() * m * tdiag.asDiagonal());  // Y = T Ỹ T
    RowVector4 r;
    for (int i = 0; i < 4; ++i) r(i) = x.at(p.kbar_first[j] - 1 + i) * tdiag(i);  // K̄ = K̃̄ T
    kbar->push_back(r);
  }
}

namespace {

// The first round's grid: grid_intervals equal steps, ending exactly on v_max so that rounding
// cannot leave the top of the range outside the certified grid.
std::vector<double> UniformGrid(const SynthesisOptions& o) {
  std::vector<double> speeds;
  for (int j = 0; j <= o.grid_intervals; ++j) {
    speeds.push_back(j == o.grid_intervals
                         ? o.v_max
                         : o.v_min + (o.v_max - o.v_min) * j / o.grid_intervals);
  }
  return speeds;
}

// Builds one round's LMIs, timing the build and telling the user how large the SDP came out
// before the (possibly long) solve starts.
LmiProblem BuildRound(const model::LpvModel& model, const std::vector<double>& speeds,
                      const SynthesisOptions& o, const SdpSolver& solver, int round,
                      StepTime* build) {
  std::ostringstream head;
  head << "round " << round << ": building the LMIs on " << speeds.size() << " grid speeds";
  Progress(o, head.str());
  const Stopwatch build_time;
  LmiProblem p = BuildLmiProblem(model, speeds, o);
  *build = build_time.Elapsed();
  std::ostringstream what;
  what << "  " << p.sdp.num_variables() << " unknowns, " << p.sdp.num_blocks()
       << " LMI blocks; solving with " << solver.name();
  Progress(o, what.str());
  return p;
}

// One progress line per solve, so that a slow or marginal round shows in the log.
void ReportSolve(const SynthesisOptions& o, const SdpSolver& solver, const SolveRecord& rec) {
  std::ostringstream done;
  done << "  " << solver.name() << ": " << ToString(rec.solution.status) << " ("
       << rec.solution.native_status << "), " << rec.solution.iterations << " iterations, "
       << rec.solution.seconds << " s, worst LMI violation " << rec.worst_block_violation;
  Progress(o, done.str());
}

// Turns the solver's x into a fresh schedule on this round's grid: Y (symmetrised against
// round-off), K̄ and the gains K = K̄·Y⁻¹ the controller uses.
void ExtractSchedule(const model::LpvModel& model, const std::vector<double>& speeds,
                     const SynthesisOptions& o, const LmiProblem& p, const std::vector<double>& x,
                     GainSchedule* s) {
  *s = GainSchedule{};
  s->label = o.label;
  s->model = model;
  s->speeds = speeds;
  s->interpolation = Interpolation::kPaper;
  ExtractSolution(p, x, &s->Y, &s->Kbar);
  for (size_t j = 0; j < speeds.size(); ++j) {
    s->Y[j] = 0.5 * (s->Y[j] + s->Y[j].transpose());
    s->K.push_back(s->Y[j].llt().solve(s->Kbar[j].transpose()).transpose());
  }
}

// Records in the schedule how it was designed, so that the file says what it was made with.
void RecordDesign(const SynthesisOptions& o, double radius, const SdpSolver& solver,
                  const SolveRecord& rec, double total_seconds, int round, DesignParameters* d) {
  d->v_min = o.v_min;
  d->v_max = o.v_max;
  d->grid_intervals = o.grid_intervals;
  d->rho = o.rho;
  d->zeta = o.zeta;
  d->omega_n = o.omega_n;
  d->disk_radius = radius;
  d->actuator_limit = o.actuator_limit;
  d->margin = o.margin;
  d->y_max = o.y_max;
  d->state_scale = o.state_scale;
  d->trace_weight = o.trace_weight;
  d->decay_rate = o.decay_rate;
  d->speed_error = o.speed_error;
  d->model_box = o.model_box;
  d->two_sided_rate = o.two_sided_rate;
  d->segment_conditions = o.segment_conditions;
  d->objective =
      "minimise the speed-average of t + trace_weight * tr(Y~), t >= K Y K^T, Y~ >= I "
      "(Y~: Y of the scaled state)";
  d->solver = solver.name();
  d->status = std::string(ToString(rec.solution.status)) + " (" + rec.solution.native_status +
              "; every LMI verified to hold)";
  d->iterations = rec.solution.iterations;
  d->solve_time_s = total_seconds;
  d->refinements = round;
}

// The next round's grid: refine only where the fine check failed, so the SDP grows no more
// than it must.
std::vector<double> HalveFailingSegments(const std::vector<double>& speeds,
                                         const std::vector<int>& failing_segments) {
  // Halve every failing segment.
  std::vector<double> refined;
  std::set<int> halve(failing_segments.begin(), failing_segments.end());
  for (size_t j = 0; j + 1 < speeds.size(); ++j) {
    refined.push_back(speeds[j]);
    if (halve.count(static_cast<int>(j))) refined.push_back(0.5 * (speeds[j] + speeds[j + 1]));
  }
  refined.push_back(speeds.back());
  return refined;
}

}  // namespace

SynthesisResult Synthesize(const model::LpvModel& model, const SynthesisOptions& o) {
  ValidateOptions(o);
  auto solver = MakeSdpSolver(o.solver);
  const double radius = o.disk_radius.value_or(PaperDiskRadius(o.omega_n, o.zeta));
  std::vector<double> speeds = UniformGrid(o);

  SynthesisResult result;
  double total_seconds = 0.0;
  for (int round = 0;; ++round) {
    solver = MakeSdpSolver(o.solver);  // the chosen one each round; the fallback only where it fails
    StepTime build;
    const LmiProblem p = BuildRound(model, speeds, o, *solver, round, &build);
    std::vector<double> x;
    SolveRecord rec = SolveOnce(p, *solver, o, build, &x);
    total_seconds += rec.solution.seconds;
    ReportSolve(o, *solver, rec);
    // Only from the default solver: one asked for by name is what the user wants judged.
    if (!Usable(rec, o.margin) && o.solver == kDefaultSdpSolver && solver->name() != kFallbackSdpSolver) {
      // One solver's failure proves nothing. Measured (issue 29): SDPA 7 stops without
      // converging on the robust designs (the rate LMIs repeated per true speed or model
      // vertex, nearly alike), and reports the nominal design on [0.2, 2] m/s, N = 10,
      // infeasible (pdINF) where CSDP and DSDP solve it and the check proves the result. So
      // the same LMIs go to CSDP before the design is called infeasible or anything blamed.
      Progress(o, std::string("  ") + solver->name() + " found no solution (" + ToString(rec.solution.status) +
                      ", " + rec.solution.native_status + "); solving the same LMIs with " + kFallbackSdpSolver);
      solver = MakeSdpSolver(kFallbackSdpSolver);
      result.solves.push_back(rec);  // the failed attempt stays on record (--json's rounds)
      rec = SolveOnce(p, *solver, o, build, &x);
      total_seconds += rec.solution.seconds;
      ReportSolve(o, *solver, rec);
    }
    if (!Usable(rec, o.margin)) {
      // Proven infeasible, or stopped at a point that violates an LMI (DSDP even reports
      // "optimal" with its infeasibility variable r > 0): find the family to blame.
      DiagnoseInfeasible(model, speeds, o, *solver, rec);
    }

    const Stopwatch extract;
    GainSchedule& s = result.schedule;
    ExtractSchedule(model, speeds, o, p, x, &s);
    rec.extract = extract.Elapsed();
    s.certified_range = {speeds.front(), speeds.back()};
    RecordDesign(o, radius, *solver, rec, total_seconds, round, &s.design);

    Progress(o, "  checking the closed loop on a grid " +
                    std::to_string(o.check.points_per_interval) + "x finer");
    const Stopwatch check;
    result.check = CheckSchedule(s, model, o.check);
    rec.check = check.Elapsed();
    result.solves.push_back(rec);
    if (result.check.passed) {
      Progress(o, "  check passed on the whole range");
      break;
    }
    Progress(o, "  check fails at " + FormatRanges(result.check.failing));
    if (round >= o.max_refinements) {
      Progress(o, "  no refinement rounds left");
      break;
    }
    speeds = HalveFailingSegments(speeds, result.check.failing_segments);
  }
  GainSchedule& s = result.schedule;
  if (!std::isnan(result.check.certified.first)) {
    s.certified_range = {result.check.certified.first, result.check.certified.second};
  } else {
    s.certified_range = {s.speeds.front(), s.speeds.front()};
  }
  s.schedule_id = ComputeScheduleId(s);
  return result;
}

}  // namespace riderless::gains
