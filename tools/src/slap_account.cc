#include "slap_account.h"

#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "record_figures.h"
#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/run_summary.h"

namespace riderless::tools {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The controller's law, in-process: u = K(v)·x with v clamped to the certified range, fresh
// every period (as in lockstep, where time waits for the command).
class ScheduleSource final : public plant::CommandSource {
 public:
  explicit ScheduleSource(const gains::GainSchedule& s) : eval_(s) {}
  plant::CommandSample Command(const plant::PlantState& s) override {
    const gains::RowVector4 k = eval_.Evaluate(s.v).K;
    const double u = k(0) * s.phi + k(1) * s.delta + k(2) * s.phi_dot + k(3) * s.delta_dot;
    return {plant::CommandSample::Status::kFresh, u, 0.0};
  }

 private:
  gains::GainScheduleEvaluator eval_;
};

plant::Scenario SlapScenario(double pulse_s) {
  plant::Scenario s = plant::NamedScenario("paper-slap");
  if (s.disturbances.size() != 1) throw std::logic_error("paper-slap: expected one pulse");
  s.disturbances[0].duration = pulse_s;
  return s;
}

}  // namespace

SlapResponse MeasureSlap(const plant::Record& record, double pulse_s, double torque_Nm,
                         double torque_limit) {
  SlapResponse r;
  r.pulse_s = pulse_s;
  r.impulse_Nms = std::abs(torque_Nm) * pulse_s;
  const Peak peak = PeakRoll(record);
  r.peak_deg = peak.value / kDeg;
  r.peak_t = peak.t;
  const auto settled = SettledBelow(record, 0.75 * kDeg);
  r.below_075_t = settled ? *settled : kNaN;
  r.tail_decay = settled && *settled > peak.t && std::abs(r.peak_deg) > 0.75
                     ? std::log(std::abs(r.peak_deg) / 0.75) / (*settled - peak.t)
                     : kNaN;
  double dt = 0.0;
  for (size_t i = 0; i < record.rows.size(); ++i) {
    const auto& row = record.rows[i];
    r.steer_max_deg = std::max(r.steer_max_deg, std::abs(row.delta) / kDeg);
    r.torque_max = std::max(r.torque_max, std::abs(row.u_applied));
    if (i + 1 < record.rows.size()) dt = record.rows[i + 1].t - row.t;
    if (std::abs(row.u_applied) >= torque_limit * (1 - 1e-9)) r.saturated_s += dt;
  }
  return r;
}

plant::Record SimulateScenario(const plant::Scenario& scenario, const gains::GainSchedule& schedule,
                               const plant::SimulatorConfig& config) {
  plant::BicycleSimulator sim = plant::MakeSimulator(scenario, schedule.model, config);
  ScheduleSource source(schedule);
  plant::RunSummary summary(sim.period());
  plant::PlantLoop loop(sim, source, summary, nullptr, scenario.duration);
  plant::Record out;
  out.estimate = true;
  for (;;) {
    const plant::PlantState given = sim.read();  // what the law is given this period
    if (!loop.Tick().ran) break;
    const plant::PeriodRecord& p = sim.last_period();
    plant::RecordRow row{p.t, p.x[0], p.x[1], p.x[2], p.x[3], p.v, p.u_cmd, p.u_applied, p.t_phi, 0.0,
                         kNaN, kNaN, kNaN, kNaN, 0, plant::CommandSample::Status::kFresh};
    row.phi_hat = given.phi;
    row.delta_hat = given.delta;
    row.phi_dot_hat = given.phi_dot;
    row.delta_dot_hat = given.delta_dot;
    row.v_hat = given.v;
    row.gyro_bias = p.gyro_bias;
    row.gyro_bias_hat = p.gyro_bias_estimate;
    out.rows.push_back(row);
  }
  return out;
}

SlapResponse SimulateSlap(const gains::GainSchedule& schedule, double pulse_s) {
  const plant::Scenario s = SlapScenario(pulse_s);
  return MeasureSlap(SimulateScenario(s, schedule), pulse_s, s.disturbances[0].torque);
}

SlapResponse FitSlapPulse(const gains::GainSchedule& schedule, double peak_deg) {
  // |peak| grows with the pulse (an impulse into a stable loop); bisect on the duration.
  double lo = 0.0, hi = 0.5;
  if (std::abs(SimulateSlap(schedule, hi).peak_deg) < std::abs(peak_deg)) {
    throw std::runtime_error("no slap of up to 0.5 s reaches a roll peak of " + std::to_string(peak_deg) + "°");
  }
  while (hi - lo > 1e-4) {
    const double mid = 0.5 * (lo + hi);
    (std::abs(SimulateSlap(schedule, mid).peak_deg) < std::abs(peak_deg) ? lo : hi) = mid;
  }
  return SimulateSlap(schedule, 0.5 * (lo + hi));
}

double SlowestPole(const gains::GainSchedule& schedule, double v_lo, double v_hi) {
  const gains::GainScheduleEvaluator eval(schedule);
  double slowest = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 100; ++i) {
    const double v = v_lo + (v_hi - v_lo) * i / 100.0;
    const Eigen::EigenSolver<gains::Matrix4> es(
        schedule.model.A(v) + schedule.model.B() * eval.Evaluate(v).K, false);
    for (int k = 0; k < 4; ++k) slowest = std::max(slowest, es.eigenvalues()(k).real());
  }
  return slowest;
}

std::string SlapAccountText(const SlapResponse& a, const SlapResponse& b, double slowest_a,
                            double slowest_b) {
  char buf[1600];
  std::snprintf(
      buf, sizeof buf,
      "The slap's duration is the one unknown (the paper gives \"about 26 N·m\", impulsive). "
      "Fitted openly to the paper's peak of −2.75°: %.1f ms (%.2f N·m·s) with the least-gain "
      "schedule, %.1f ms (%.2f N·m·s) with the paper-sized one. With those, the observables "
      "the fit did not use: the peak at %.2f s and %.2f s (paper ≈ 0.6 s); |φ| below 0.75° "
      "from %.2f s and %.2f s (paper ≈ 5.6 s), a tail decay of %.2f and %.2f 1/s against the "
      "paper's 0.26 1/s (its Fig. 9 gives 0.31: 2.25° → 0.1° in 10 s); steer up to %.1f° and "
      "%.1f°, torque up to %.2f and %.2f N·m (paper: < 1.5 N·m). The slowest closed-loop pole "
      "at 1.6–2.1 m/s is %.2f and %.2f 1/s; the fitted tails decay %.1f× and %.1f× as fast as "
      "the paper's. What the model leaves out could slow the tail: the servo (a position servo "
      "modified for torque, with its own lag and bandwidth), friction and backlash in the "
      "steering head and lever (a dead band that lets small rolls linger), and the paper's "
      "roll itself, which is an estimate — the integral of a rate gyro, started from a "
      "pendulum — whose drift decays on its own time scale, not the bicycle's.",
      a.pulse_s * 1e3, a.impulse_Nms, b.pulse_s * 1e3, b.impulse_Nms, a.peak_t, b.peak_t, a.below_075_t,
      b.below_075_t, a.tail_decay, b.tail_decay, a.steer_max_deg, b.steer_max_deg, a.torque_max,
      b.torque_max, slowest_a, slowest_b, a.tail_decay / 0.26, b.tail_decay / 0.26);
  return buf;
}

}  // namespace riderless::tools
