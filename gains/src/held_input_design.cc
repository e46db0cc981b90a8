#include "riderless/gains/held_input_design.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <cstdio>

#include <Eigen/Cholesky>

#include "riderless/gains/delay_margin.h"
#include "riderless/gains/sdp_problem.h"

namespace riderless::gains {
namespace {

using Eigen::MatrixXd;

std::string Num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// The open delayed loop z_{k+1} = F z_k + G u_k, z = [x̃, u_{k−1}, …, u_{k−h}], for the delay τ,
// in the scaled state x̃ = S⁻¹x: taken from delay_margin.h's DelayedClosedLoop, the one
// description of the delayed loop. With no feedback its matrix is F; feeding u_{k−1} back with
// gain 1 adds G·e₅ᵀ, so G is the difference in that column.
struct OpenLoop {
  MatrixXd f, g;
};

OpenLoop OpenDelayedLoop(const Matrix4& a, const Vector4& b, double period, double tau, int h,
                         const Eigen::Vector4d& scale) {
  std::vector<double> none(static_cast<std::size_t>(h), 0.0), first = none;
  first[0] = 1.0;
  const MatrixXd f = DelayedClosedLoop(a, b, RowVector4::Zero(), none, period, tau);
  if (f.rows() != 4 + h) throw std::logic_error("OpenDelayedLoop: the delay needs more held inputs");
  const MatrixXd g = DelayedClosedLoop(a, b, RowVector4::Zero(), first, period, tau).col(4) - f.col(4);
  // x = S x̃ on the first four coordinates; the held inputs are torques, unscaled.
  Eigen::VectorXd sz = Eigen::VectorXd::Ones(4 + h);
  sz.head<4>() = scale;
  return {sz.cwiseInverse().asDiagonal() * f * sz.asDiagonal(), sz.cwiseInverse().asDiagonal() * g};
}

AffineMatrix SymmetricVariables(int n, SdpProblem* sdp) {
  int t = sdp->AddVariables(n * (n + 1) / 2);
  AffineMatrix p(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = i; k < n; ++k, ++t) {
      MatrixXd e = MatrixXd::Zero(n, n);
      e(i, k) = e(k, i) = 1.0;
      p = p + AffineMatrix::Variable(t, e);
    }
  }
  return p;
}

AffineMatrix RowVariables(int n, SdpProblem* sdp) {
  int t = sdp->AddVariables(n);
  AffineMatrix w(1, n);
  for (int i = 0; i < n; ++i, ++t) {
    MatrixXd e = MatrixXd::Zero(1, n);
    e(0, i) = 1.0;
    w = w + AffineMatrix::Variable(t, e);
  }
  return w;
}

}  // namespace

int HeldInputCount(double delay_s, double period_s) {
  return static_cast<int>(std::floor(delay_s / period_s + 1e-9)) + 1;
}

namespace {

void Validate(const std::vector<double>& speeds, const HeldInputDesignOptions& o) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("held-input design: " + what);
  };
  require(speeds.size() >= 2, "needs at least 2 speeds");
  for (size_t j = 1; j < speeds.size(); ++j) require(speeds[j] > speeds[j - 1], "speeds must increase");
  require(std::isfinite(o.period_s) && o.period_s > 0, "period " + Num(o.period_s) + " s; expected > 0");
  require(std::isfinite(o.delay_s) && o.delay_s > 0 &&
              HeldInputCount(o.delay_s, o.period_s) <= static_cast<int>(kMaxHeldInputs),
          "delay " + Num(o.delay_s) + " s; expected 0 < D < " +
              Num(static_cast<double>(kMaxHeldInputs) * o.period_s) +
              " s (the controller remembers its last " + std::to_string(kMaxHeldInputs) + " commands)");
  require(std::isfinite(o.delay_step_s) && o.delay_step_s > 0 && o.delay_step_s <= o.delay_s,
          "delay step " + Num(o.delay_step_s) + " s; expected 0 < step <= D");
  require(o.delay_s / o.delay_step_s <= 400, "more than 400 delays in the grid; expected a coarser step");
  require(std::isfinite(o.rho) && o.rho >= 0, "rho " + Num(o.rho) + "; expected >= 0");
  require(std::isfinite(o.decay_rate) && o.decay_rate >= 0, "decay rate; expected >= 0");
  require(std::isfinite(o.margin) && o.margin >= 0, "margin; expected >= 0");
  require(std::isfinite(o.state_scale) && o.state_scale > 0, "state scale; expected > 0");
  require(std::isfinite(o.actuator_limit) && o.actuator_limit > 0, "actuator limit; expected > 0");
  require(o.initial_state_scale.allFinite() && (o.initial_state_scale.array() > 0).all(),
          "initial state scale; expected > 0");
}

}  // namespace


HeldInputDesign DesignHeldInputFeedback(const model::LpvModel& model,
                                        const std::vector<double>& speeds,
                                        const HeldInputDesignOptions& o) {
  Validate(speeds, o);
  const int h = HeldInputCount(o.delay_s, o.period_s);
  const int n = 4 + h;
  const int n_speeds = static_cast<int>(speeds.size());
  const Eigen::Vector4d scale(1.0, 1.0, o.state_scale, o.state_scale);
  std::vector<double> taus;
  for (int i = 0; i * o.delay_step_s < o.delay_s - 1e-12; ++i) taus.push_back(i * o.delay_step_s);
  taus.push_back(o.delay_s);

  SdpProblem sdp;
  const int family = sdp.AddFamily("held-input delay");
  std::vector<AffineMatrix> z, w;
  std::vector<int> t_var;
  for (int j = 0; j < n_speeds; ++j) {
    z.push_back(SymmetricVariables(n, &sdp));
    w.push_back(RowVariables(n, &sdp));
    t_var.push_back(sdp.AddVariables(1));
  }
  MatrixXd floor = MatrixXd::Zero(n, n);
  floor.diagonal().head(4) = o.initial_state_scale.cwiseAbs2();
  floor.diagonal().tail(h).setConstant(o.actuator_limit * o.actuator_limit);
  const double contraction = std::exp(-2.0 * o.decay_rate * o.period_s);
  const double step = o.rho * o.period_s;
  const AffineMatrix eps = AffineMatrix::Constant(o.margin * MatrixXd::Identity(2 * n, 2 * n));
  for (int j = 0; j < n_speeds; ++j) {
    sdp.AddLmi(z[j] - AffineMatrix::Constant(floor), +1, family);
    MatrixXd tm = MatrixXd::Zero(1, 1);
    tm(0, 0) = 1.0;
    sdp.AddLmi(AffineMatrix::Blocks(AffineMatrix::Variable(t_var[j], tm), w[j], w[j].transpose(), z[j]),
               +1, family);
    sdp.SetObjective(t_var[j], 1.0 / n_speeds);
    // Z one period later, at v ± ρT on the segment that side (the end segment beyond the ends).
    // Z(v⁺) is linear on each side of v_j, so the frozen speed and both ends cover every v⁺.
    std::vector<AffineMatrix> next{z[j]};
    if (step > 0) {
      const int up = std::min(j + 1, n_speeds - 1), up_from = up - 1;
      const int down = std::max(j - 1, 0), down_to = down + 1;
      next.push_back(z[j] + (z[up] - z[up_from]) * (step / (speeds[up] - speeds[up_from])));
      next.push_back(z[j] - (z[down_to] - z[down]) * (step / (speeds[down_to] - speeds[down])));
    }
    const Matrix4 a = model.A(speeds[j]);
    for (double tau : taus) {
      const OpenLoop p = OpenDelayedLoop(a, model.B(), o.period_s, tau, h, scale);
      const AffineMatrix m = p.f * z[j] + p.g * w[j];
      for (const AffineMatrix& zn : next) {
        sdp.AddLmi(AffineMatrix::Blocks(zn * contraction, m, m.transpose(), z[j]) - eps, +1, family);
      }
    }
  }
  const auto solver = MakeSdpSolver(o.solver);
  HeldInputDesign out;
  out.solution = solver->Solve(sdp, {});
  const std::vector<double> x = std::move(out.solution.x);
  out.solution.x.clear();
  // Usable as lmi_synthesis.cc judges a solve: converged or feasible, and every LMI holding to
  // half its margin at the returned point (a stalled solve can return one that does not).
  const bool solved = out.solution.status == SdpStatus::kOptimal ||
                      out.solution.status == SdpStatus::kFeasible ||
                      out.solution.status == SdpStatus::kNotConverged;
  if (static_cast<int>(x.size()) == sdp.num_variables()) {
    const auto mins = sdp.BlockMinEigenvalues(x);
    out.worst_block_violation = -*std::min_element(mins.begin(), mins.end());
  }
  if (!solved || static_cast<int>(x.size()) != sdp.num_variables() ||
      out.worst_block_violation > 0.5 * std::max(o.margin, 1e-9)) {
    throw std::runtime_error("held-input design for " + Num(o.delay_s * 1e3) + " ms on [" +
                             Num(speeds.front()) + ", " + Num(speeds.back()) + "] m/s: " +
                             ToString(out.solution.status) + " (" + out.solution.native_status +
                             "; worst LMI violation " + Num(out.worst_block_violation) +
                             "); try a shorter delay or a narrower speed range");
  }
  for (int j = 0; j < n_speeds; ++j) {
    const MatrixXd zj = z[j].Evaluate(x), wj = w[j].Evaluate(x);
    const Eigen::LLT<MatrixXd> llt(zj);
    if (llt.info() != Eigen::Success) {
      throw std::runtime_error("held-input design: Z at " + Num(speeds[j]) + " m/s is not positive definite");
    }
    const MatrixXd kaug = llt.solve(wj.transpose()).transpose();  // W Z⁻¹ (Z symmetric)
    HeldInputGains g;
    g.v = speeds[j];
    for (int i = 0; i < 4; ++i) g.k(i) = kaug(0, i) / scale(i);  // u = K̃ x̃ = K̃ S⁻¹ x
    for (int i = 0; i < h; ++i) g.held.push_back(kaug(0, 4 + i));
    out.gains.push_back(std::move(g));
  }
  return out;
}

GainSchedule HeldInputSchedule(const model::LpvModel& model, const HeldInputDesign& design,
                               const HeldInputDesignOptions& o, const std::string& label,
                               CheckReport* check) {
  GainSchedule s;
  s.label = label;
  s.model = model;
  s.interpolation = Interpolation::kLinearK;
  DesignParameters& d = s.design;
  d.v_min = design.gains.front().v;
  d.v_max = design.gains.back().v;
  d.grid_intervals = static_cast<int>(design.gains.size()) - 1;
  d.rho = o.rho;
  d.zeta = 0.0;  // no pole region: the region is the sampled loop's at every delay in [0, D]
  d.actuator_limit = o.actuator_limit;
  d.decay_rate = o.decay_rate;
  d.margin = o.margin;
  d.state_scale = o.state_scale;
  d.delay_ms = o.delay_s * 1e3;
  d.objective = "held-input feedback for every command delay in [0, " + Num(d.delay_ms) +
                " ms] (one Lyapunov matrix per speed over the delay grid, step " +
                Num(o.delay_step_s * 1e3) + " ms); minimise the torque bound over the initial ellipsoid";
  d.solver = o.solver;
  d.status = ToString(design.solution.status);
  d.iterations = design.solution.iterations;
  d.solve_time_s = design.solution.seconds;
  for (const HeldInputGains& g : design.gains) {
    s.speeds.push_back(g.v);
    s.K.push_back(g.k);
    s.Y.push_back(Matrix4::Identity());
    s.Kbar.push_back(g.k);
    s.held.push_back(g.held);
  }
  s.certified_range = {s.speeds.front(), s.speeds.back()};
  CheckOptions co;
  co.delay_margin_options.period_s = o.period_s;
  *check = CheckSchedule(s, model, co);
  if (std::isnan(check->certified.first)) {
    s.certified_range = {s.speeds.front(), s.speeds.front()};
  } else {
    s.certified_range = {check->certified.first, check->certified.second};
  }
  s.schedule_id = ComputeScheduleId(s);
  return s;
}

}  // namespace riderless::gains
