#pragma once

/// @file
/// The slap experiment (Figs. 13–15), accounted for with one unknown. The paper states the
/// slap's torque ("about 26 N·m", "impulsive") but not its duration, so the pulse — its
/// duration at −26 N·m, i.e. its angular impulse — is the one quantity a simulation must
/// assume. Here it is fitted openly, per schedule, to the one number of the figure it can
/// set (the roll peak, −2.75°); everything else the figures show is then a prediction to
/// compare: when the peak comes, how fast the roll tail decays, how far the steering goes
/// and how much torque it takes. The runs are in-process (the simulator of `riderless run
/// --mode lockstep`, u = K(v)·x with the controller's evaluator, fresh each period), so a
/// fit's dozen runs take milliseconds.

#include <string>

#include "riderless/gains/gain_schedule.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/scenario.h"

namespace riderless::tools {

/// What the paper's slap figures can be compared on, read off one run.
struct SlapResponse {
  double pulse_s = 0.0;       ///< the pulse's duration at the scenario's torque, s
  double impulse_Nms = 0.0;   ///< |torque| · duration, N·m·s
  double peak_deg = 0.0;      ///< signed roll peak, degrees (Fig. 13: −2.75°)
  double peak_t = 0.0;        ///< s (Fig. 13: ≈ 0.6 s)
  /// When |φ| is below 0.75° for good (Fig. 13: "around 5.6 s"); NaN if it never is.
  double below_075_t = 0.0;
  /// ln(|peak| / 0.75°) / (below_075_t − peak_t), 1/s: the paper's own two points give
  /// ln(2.75/0.75)/5.0 = 0.26 1/s. NaN if it never settles.
  double tail_decay = 0.0;
  double steer_max_deg = 0.0;   ///< max |δ|, degrees (the paper prints no steer figure)
  double torque_max = 0.0;      ///< max |T_δ applied|, N·m (Fig. 14: < 1.5 N·m)
  double saturated_s = 0.0;     ///< time at the actuator limit, s
};

/// The figures of a slap record (a run through the services, or SimulateScenario's); a
/// period counts as saturated when |T_δ applied| is at `torque_limit`.
SlapResponse MeasureSlap(const plant::Record& record, double pulse_s, double torque_Nm,
                         double torque_limit = 1.5);

/// `scenario` run in-process under `schedule` (u = K(v)·x each period, v clamped to the
/// certified range as the controller does), recorded every period, the estimate's columns
/// too (with `config.sensors` on, what the sensor chain gave the law). A run that falls ends
/// early: fewer rows than the scenario's periods.
plant::Record SimulateScenario(const plant::Scenario& scenario, const gains::GainSchedule& schedule,
                               const plant::SimulatorConfig& config = {});

/// The paper-slap scenario with its pulse lasting `pulse_s`, run in-process.
SlapResponse SimulateSlap(const gains::GainSchedule& schedule, double pulse_s);

/// The pulse duration whose slap peaks at `peak_deg` (bisection on SimulateSlap, to 0.1 ms),
/// and the response it gives. Throws std::runtime_error if no duration up to 0.5 s does.
SlapResponse FitSlapPulse(const gains::GainSchedule& schedule, double peak_deg = -2.75);

/// The slowest closed-loop mode of A(v) + B·K(v) over [v_lo, v_hi]: the largest real part of
/// a pole, 1/s (for the tail: the paper's roll falls at about 0.26–0.31 1/s).
double SlowestPole(const gains::GainSchedule& schedule, double v_lo, double v_hi);

/// One paragraph: the pulse fitted for each schedule and the observables compared with the
/// paper's, and what could explain the slower tail (for the report and the claims table).
std::string SlapAccountText(const SlapResponse& least_gain, const SlapResponse& paper_gain,
                            double slowest_least, double slowest_paper);

}  // namespace riderless::tools
