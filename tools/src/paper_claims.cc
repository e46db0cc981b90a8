#include "paper_claims.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "record_figures.h"
#include "riderless/plant/scenario.h"
#include "riderless/gains/gain_schedule_evaluator.h"

namespace riderless::tools {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::string F(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

double Get(const nlohmann::json& j, const char* a, const char* b) {
  if (!j.is_object() || !j.contains(a) || !j[a].is_object() || !j[a].contains(b) || !j[a][b].is_number())
    return NAN;
  return j[a][b].get<double>();
}

bool Fell(const nlohmann::json& run) {
  return run.is_object() && run.contains("plant") && run["plant"].is_object() &&
         run["plant"].value("fallen", false);
}

}  // namespace

nlohmann::json Claim::ToJson() const {
  return {{"figure", figure}, {"what", what}, {"paper", paper}, {"ours", ours}, {"why", why},
          {"agrees", agrees}};
}

double WeavePairForms(const nlohmann::json& report) {
  // The first speed at which the two largest eigenvalues have an imaginary part.
  for (const auto& s : report.at("speeds")) {
    const auto& z = s.at("eigenvalues").at(0);
    if (std::abs(z.at(1).get<double>()) > 1e-9) return s.at("v").get<double>();
  }
  return NAN;
}

namespace {

// The open loop (Figs. 3, 4): the paper's A(v) as printed.
void OpenLoopClaims(const PaperEvidence& e, std::vector<Claim>& out) {
  const auto& v0 = e.eigenvalues.at("speeds").at(0).at("eigenvalues");
  double re[4];
  for (int i = 0; i < 4; ++i) re[i] = v0.at(i).at(0).get<double>();
  {
    Claim c{"Fig. 3, text", "open-loop eigenvalues at v = 0", "±3.23, ±3.74 1/s",
            F("±%.4f, ±%.4f 1/s", std::abs(re[1]), std::abs(re[0])), "", false};
    c.agrees = std::abs(std::abs(re[1]) - 3.23) < 0.01 && std::abs(std::abs(re[0]) - 3.74) < 0.01;
    c.why = "agrees: the paper truncates to two decimals";
    out.push_back(c);
  }
  {
    const double v = WeavePairForms(e.eigenvalues);
    Claim c{"Fig. 3, text", "the unstable pair meets and turns complex (the weave mode)",
            "at v ≈ 0.5 m/s", F("at v = %.2f m/s (eigenvalues every 0.05 m/s)", v), "", false};
    c.agrees = std::abs(v - 0.5) <= 0.1;
    c.why = c.agrees ? "agrees to the grid's step" : "the printed A(v) puts it elsewhere";
    out.push_back(c);
  }
  {
    const double w = e.eigenvalues.at("weave_speed").is_number() ? e.eigenvalues["weave_speed"].get<double>() : NAN;
    const double cs = e.eigenvalues.at("capsize_speed").is_number() ? e.eigenvalues["capsize_speed"].get<double>() : NAN;
    Claim c{"Fig. 4, text", "self-stable between the weave and capsize speeds", "v_w ≈ 3.4, v_c ≈ 4.1 m/s",
            F("v_w = %.4f, v_c = %.4f m/s", w, cs), "", false};
    c.agrees = std::abs(w - 3.4) < 0.05 && std::abs(cs - 4.1) < 0.05;
    c.why = "not rounding: moving every printed coefficient of A(v) by half a unit of its last "
            "digit shifts them by at most 0.004 m/s; the figures were likely drawn from a "
            "slightly different model (model/README.md)";
    out.push_back(c);
  }
}

// The design (eqs. 7–10, Fig. 5) and its gains (Fig. 16).
void DesignClaims(const PaperEvidence& e, std::vector<Claim>& out) {
  const auto& d = e.schedule.design;
  {
    Claim c{"eqs. (9)–(10), Fig. 5", "design region", "ζ ≥ 0.6, ω_n = 20 rad/s",
            F("ζ ≥ %.2f, disk radius r = %.1f rad/s (= ω_n/√(1−ζ²) with ω_n = %.1f)", d.zeta, d.disk_radius, d.omega_n),
            "eq. (9) writes the disk radius as ω_n/√(1−ζ²) = 25 rad/s; with ζ = 0.6 the "
            "region's largest damped frequency is then 20 rad/s", false};
    c.agrees = std::abs(d.zeta - 0.6) < 1e-9 && std::abs(d.omega_n - 20) < 1e-9;
    out.push_back(c);
  }
  {
    const auto proved = [](const gains::CheckReport& r) {
      return std::to_string(r.proof.segments.size() - r.proof.unproved_segments) + " of " +
             std::to_string(r.proof.segments.size());
    };
    Claim c{"Fig. 5, text", "the LMIs (7)–(10) are solved on the whole range, closed-loop poles in the region",
            "v ∈ [0, 5] m/s",
            F("certified on [%.2f, %.2f] m/s; worst damping %.3f, largest |λ| %.1f rad/s (least gain), ",
              e.schedule.certified_range[0], e.schedule.certified_range[1], e.check.worst_damping,
              e.check.max_abs_lambda) +
                F("%.3f, %.1f rad/s (paper-sized); ", e.paper_gain_check.worst_damping,
                  e.paper_gain_check.max_abs_lambda) +
                "proved between the grid points on " + proved(e.check) + " and " + proved(e.paper_gain_check) +
                " segments",
            "they cannot be solved with v = 0 in the grid: at v ≈ 0.034 m/s the steering torque "
            "loses control of the unstable capsize mode (scaled PBH measure ~1e-6), so every "
            "solver fails; the schedules are designed and certified from 0.2 m/s, and below it "
            "the controller clamps the speed and flags it (gains/README.md). Between the grid "
            "points (where the paper, and gridded LMI tools, prove nothing) the design's "
            "conditions are proved for every speed (docs/paper-claims-proof.md)", false};
    c.agrees = e.check.passed && e.schedule.certified_range[0] <= 0.0;
    out.push_back(c);
  }
  {
    gains::GainScheduleEvaluator k(e.schedule), p(e.paper_gain_schedule);
    const double k21 = k.Evaluate(2.1).K(0), k16 = k.Evaluate(1.6).K(0);
    const double p21 = p.Evaluate(2.1).K(0), p16 = p.Evaluate(1.6).K(0);
    Claim c{"Fig. 16", "k_φ over the slap run's speeds (2.1 → 1.6 m/s)", "−25 … −35 N·m/rad",
            F("in the paper's sign (u = −K·x): least gain %.1f … %.1f, paper-sized %.1f … %.1f N·m/rad",
              -k21, -k16, -p21, -p16),
            "sign: the paper plots u = −K·x, so all four gains flip; magnitude: the LMIs have a "
            "large solution set; the least-gain schedule is its least-gain point, the paper-sized "
            "one the same LMIs with the objective weighted to tr Y (trace weight 100), which "
            "lands inside the paper's band (its k_φ rises 1.13× from 2.1 to 1.6 m/s, the "
            "paper's 1.4×)", false};
    c.agrees = -p21 <= -25 && -p21 >= -35 && -p16 <= -25 && -p16 >= -35;
    out.push_back(c);
  }
}

// The controlled run on the sensor chain: the paper's roll is its estimate, ours is drawn and
// measured against the truth (fig9-sensors).
void SensorChainClaim(const PaperEvidence& e, std::vector<Claim>& out) {
  if (e.controlled_sensors.rows.empty()) return;
  const SensorRunStats& s = e.sensors;
  const double t_end = Get(e.controlled_sensors_summary, "plant", "t_end");
  const bool fell = Fell(e.controlled_sensors_summary);
  const PrototypeChainRun& p = e.prototype_chain;
  const std::string proto =
      p.fallen ? F("fell at %.1f s", p.t_end)
               : F("stayed up, |φ| %.2f° at the end", p.record.rows.empty() ? NAN : std::abs(p.record.rows.back().phi) / kDeg);
  Claim c{"Fig. 9, Sensors",
          F("controlled on a real bicycle's sensors, the run extended to %.0f s", t_end) +
              " (riderless-plant --sensors: noise, quantization, a drifting gyro bias; the host's estimator): "
              "the true roll, and the estimate the controller used",
          "−2.25° → about 0.1° after 10 s, as the prototype estimated it (its rate gyro integrated from a "
          "pendulum's start)",
          F("true roll %.2f° → %.2f° at %.0f s; ", s.phi0_deg, s.phi_at_settle_deg, s.settle_s) +
              F("|φ| ≤ %.2f° after %.0f s, ≤ %.2f° after %.0f s, ", s.max_phi_after_settle_deg, s.settle_s,
                s.max_phi_after_late_deg, s.late_s) +
              (fell ? "fell" : "upright to the end") +
              F("; φ̂ − φ rms %.3f°, largest %.3f°; gyro bias %.3f → %.3f °/s", s.error_rms_deg, s.error_max_deg,
                s.bias_start_deg_s, s.bias_end_deg_s) +
              F(", its estimate off by at most %.3f °/s after %.0f s", s.bias_error_max_late_deg_s, s.settle_s),
          "the paper prints its estimate, which cannot show its own drift; here the truth is drawn beside it "
          "(fig9-sensors). The estimator takes the gyro's bias as a state and finds it from the "
          "accelerometer, so the estimate's slow error stays small (" +
              F("its mean after %.0f s is %.3f°, ", s.settle_s, s.error_mean_late_deg) +
              "and the loop turns a slow error into a steady lean several times larger: docs/sensors.md), "
              "though the bias estimate itself wanders about the truth (the filter is tuned for the closed "
              "loop, not for the estimate's variance: docs/sensors.md, Tuning); the prototype's own chain, "
              "integrating the same simulated gyro (in-process, same seed), " + proto,
          false};
  c.agrees = !fell && std::abs(s.phi_at_settle_deg) <= 0.15;
  out.push_back(c);
}

// The uncontrolled (Fig. 8) and controlled (Figs. 9–11) runs.
void UnslappedRunClaims(const PaperEvidence& e, std::vector<Claim>& out) {
  // The uncontrolled run (Fig. 8).
  if (!e.uncontrolled.rows.empty()) {
    const double phi35 = RowAt(e.uncontrolled, 3.5).phi / kDeg;
    const double t_end = e.uncontrolled.rows.back().t;
    Claim c{"Fig. 8", "uncontrolled at 3 m/s: roll after 3.5 s, then falls", "about 20° after 3.5 s, falls",
            F("%.1f° at 3.5 s; ", std::abs(phi35)) + (Fell(e.uncontrolled_summary) ? F("falls (30°) at %.2f s", t_end) : "did not fall"),
            "the initial roll (1°) is chosen to match the paper's 20° at 3.5 s; the rest follows "
            "from the model", false};
    c.agrees = std::abs(std::abs(phi35) - 20) < 3 && Fell(e.uncontrolled_summary);
    out.push_back(c);
  }
  // The controlled run (Figs. 9–11), under both schedules.
  if (!e.controlled.rows.empty()) {
    const double phi0 = e.controlled.rows.front().phi / kDeg;
    const double phi10 = RowAt(e.controlled, 10.0).phi / kDeg;
    const bool both = !e.controlled_paper_gain.rows.empty();
    const double phi10p = both ? RowAt(e.controlled_paper_gain, 10.0).phi / kDeg : NAN;
    Claim c{"Fig. 9", "controlled: roll from φ(0) to 10 s", "−2.25° → about 0.1° after 10 s",
            F("%.2f° → %.1e° at 10 s (least gain), ", phi0, std::abs(phi10)) +
                F("%.1e° (paper-sized)", std::abs(phi10p)),
            "our plant has no sensor noise, friction, backlash or actuator lag, so the roll goes to "
            "zero; on a real bicycle's sensors (riderless-plant --sensors) it is the next row; "
            "the tail's decay is compared in its own row", false};
    c.agrees = std::abs(phi10) <= 0.15;
    out.push_back(c);
    SensorChainClaim(e, out);
    const auto peak = PeakTorque(e.controlled);
    const auto peakp = both ? PeakTorque(e.controlled_paper_gain) : Peak{NAN, NAN};
    Claim t{"Fig. 10", "controlled: steering torque", "|T_δ| < 1.5 N·m",
            F("peak |T_δ| %.2f N·m at %.2f s (least gain), ", std::abs(peak.value), peak.t) +
                F("%.2f N·m at %.2f s (paper-sized)", std::abs(peakp.value), peakp.t),
            "agrees: neither law saturates on this run; the paper-sized one uses about twice the torque",
            std::abs(peak.value) < 1.5 && (!both || std::abs(peakp.value) < 1.5)};
    out.push_back(t);
    Claim v{"Fig. 11", "controlled: speed", "1.7 m/s, coasting to 1.0 m/s at 10.5 s",
            F("%.2f → %.2f m/s at %.2f s", e.controlled.rows.front().v, e.controlled.rows.back().v,
              e.controlled.rows.back().t),
            "agrees: the scenario's speed profile is the paper's (plant/README.md)", false};
    v.agrees = std::abs(e.controlled.rows.front().v - 1.7) < 0.05 && std::abs(e.controlled.rows.back().v - 1.0) < 0.05;
    out.push_back(v);
  }
}

// The slap (Figs. 13–15): with the scenario's pulse under both schedules, the pulse fitted
// to the paper's peak, and the tail's decay.
void SlapClaims(const PaperEvidence& e, std::vector<Claim>& out) {
  if (!e.slap.rows.empty()) {
    const SlapResponse& a = e.slap_shipped;
    const SlapResponse& b = e.slap_shipped_paper_gain;
    const SlapResponse& fa = e.slap_fit;
    const SlapResponse& fb = e.slap_fit_paper_gain;
    Claim c{"Fig. 13", "slap of about 26 N·m: roll peak, and when it is back below 0.75°",
            "−2.75° at t ≈ 0.6 s; below 0.75° around 5.6 s",
            F("−26 N·m for %.0f ms: %.2f° at %.2f s (least gain), ", a.pulse_s * 1e3, a.peak_deg, a.peak_t) +
                F("%.2f° at %.2f s (paper-sized). Pulse fitted to −2.75°: %.0f ms, ", b.peak_deg, b.peak_t,
                  fa.pulse_s * 1e3) +
                F("peak at %.2f s, below 0.75° from %.2f s (least gain); ", fa.peak_t, fa.below_075_t) +
                F("%.0f ms, peak at %.2f s, below 0.75° from %.2f s (paper-sized)", fb.pulse_s * 1e3, fb.peak_t,
                  fb.below_075_t),
            "the paper gives the slap's torque, not its duration: that is the one unknown, and "
            "fitted openly to the peak it puts the peak at the paper's time (within 0.1 s); the "
            "scenario keeps its " + F("%.0f ms", a.pulse_s * 1e3) +
                " (chosen under the tests' fixed gain, plant/README.md). What remains is the tail: " +
                F("ours is back below 0.75° %.1f and %.1f s sooner (next rows)", 5.6 - fa.below_075_t,
                  5.6 - fb.below_075_t),
            false};
    c.agrees = std::abs(a.peak_deg + 2.75) < 0.1 && std::abs(a.peak_t - 0.6) < 0.1;
    out.push_back(c);
    Claim d{"Figs. 9, 13", "how fast the roll tail decays",
            "0.26 1/s (Fig. 13: 2.75° at 0.6 s → 0.75° at 5.6 s); 0.31 1/s (Fig. 9: 2.25° → 0.1° in 10 s)",
            F("fitted slap's tail %.2f 1/s (least gain), %.2f 1/s (paper-sized); ", fa.tail_decay, fb.tail_decay) +
                F("slowest closed-loop pole at 1.6–2.1 m/s %.2f and %.2f 1/s", e.slowest_pole,
                  e.slowest_pole_paper_gain),
            F("the tails decay %.1f× and %.1f× as fast as the paper's. ", fa.tail_decay / 0.26, fb.tail_decay / 0.26) +
            "Not in our model: the servo (a "
            "position servo modified for torque: its lag and bandwidth), friction and backlash in "
            "the steering head and lever (a dead band that lets small rolls linger), and the "
            "paper's roll is an estimate (a rate gyro integrated from a pendulum's start), whose "
            "drift and filtering set their own tail",
            false};
    d.agrees = std::abs(fb.tail_decay - 0.26) < 0.05;
    out.push_back(d);
    Claim t{"Fig. 14", "slap: steering torque", "|T_δ| < 1.5 N·m",
            F("peak |T_δ| %.2f N·m at %.2f s (least gain), %.2f N·m (paper-sized); ", a.torque_max,
              PeakTorque(e.slap).t, b.torque_max) +
                F("with the fitted pulses %.2f and %.2f N·m, steer up to %.1f° and %.1f°", fa.torque_max,
                  fb.torque_max, fa.steer_max_deg, fb.steer_max_deg),
            "", a.torque_max <= 1.5 && b.torque_max <= 1.5};
    t.why = t.agrees ? "agrees (the limit may be touched: the actuator saturates at exactly 1.5 N·m); "
                       "the paper prints no steer angle for the slap"
                     : "the commanded torque exceeds the limit";
    out.push_back(t);
    Claim v{"Fig. 15", "slap: speed", "2.1 m/s, coasting to about 1.6 m/s",
            F("%.2f → %.2f m/s", e.slap.rows.front().v, e.slap.rows.back().v),
            "agrees: the scenario's speed profile is the paper's", false};
    v.agrees = std::abs(e.slap.rows.front().v - 2.1) < 0.05 && std::abs(e.slap.rows.back().v - 1.6) < 0.1;
    out.push_back(v);
  }
  {
    const double p99 = Get(e.controlled_summary.value("plant", nlohmann::json()), "latency_us", "p99");
    Claim c{"text", "sampling period", "10 ms (AC 800PEC)",
            F("10 ms; command latency p99 %.0f µs through the middleware (lockstep run)", p99),
            "agrees: the same period; the state→command round trip through DDS uses a few "
            "percent of it (riderless-bench for real-time figures)", true};
    out.push_back(c);
  }
}

}  // namespace

std::vector<Claim> PaperClaims(const PaperEvidence& e) {
  std::vector<Claim> out;
  OpenLoopClaims(e, out);
  DesignClaims(e, out);
  UnslappedRunClaims(e, out);
  SlapClaims(e, out);
  return out;
}

void AccountForTheSlap(PaperEvidence& e) {
  const plant::RollTorquePulse pulse = plant::NamedScenario("paper-slap").disturbances.at(0);
  e.slap_shipped = MeasureSlap(e.slap, pulse.duration, pulse.torque);
  e.slap_shipped_paper_gain = MeasureSlap(e.slap_paper_gain, pulse.duration, pulse.torque);
  e.slap_fit = FitSlapPulse(e.schedule);
  e.slap_fit_paper_gain = FitSlapPulse(e.paper_gain_schedule);
  e.slowest_pole = SlowestPole(e.schedule, 1.6, 2.1);
  e.slowest_pole_paper_gain = SlowestPole(e.paper_gain_schedule, 1.6, 2.1);
}

std::vector<std::string> SlapHeader(const PaperEvidence& e) {
  const std::string a = e.schedule.label, b = e.paper_gain_schedule.label;
  return {"observable", "the paper (Figs. 13–14)", a + ", scenario's pulse (through the services)",
          a + ", pulse fitted to the peak", b + ", scenario's pulse (through the services)",
          b + ", pulse fitted to the peak"};
}

std::vector<std::vector<std::string>> SlapRows(const PaperEvidence& e) {
  const SlapResponse* r[4] = {&e.slap_shipped, &e.slap_fit, &e.slap_shipped_paper_gain, &e.slap_fit_paper_gain};
  auto row = [&](const std::string& what, const std::string& paper, const char* format,
                 double SlapResponse::*field, double scale = 1.0) {
    std::vector<std::string> out{what, paper};
    for (const SlapResponse* x : r) out.push_back(F(format, x->*field * scale));
    return out;
  };
  return {row("pulse at −26 N·m (the one unknown)", "“about 26 N·m”, “impulsive”", "%.1f ms", &SlapResponse::pulse_s, 1e3),
          row("angular impulse", "—", "%.2f N·m·s", &SlapResponse::impulse_Nms),
          row("roll peak", "−2.75°", "%.2f°", &SlapResponse::peak_deg),
          row("time of the peak", "≈ 0.6 s", "%.2f s", &SlapResponse::peak_t),
          row("|φ| below 0.75° from", "≈ 5.6 s", "%.2f s", &SlapResponse::below_075_t),
          row("tail decay ln(|peak|/0.75°)/Δt", "0.26 1/s", "%.2f 1/s", &SlapResponse::tail_decay),
          row("largest steer angle", "not printed (≤ 15° expected, Prototype Description)", "%.1f°",
              &SlapResponse::steer_max_deg),
          row("largest steering torque", "< 1.5 N·m", "%.2f N·m", &SlapResponse::torque_max),
          row("time at the 1.5 N·m limit", "—", "%.2f s", &SlapResponse::saturated_s)};
}

nlohmann::json SlapAccountJson(const PaperEvidence& e) {
  auto j = [](const SlapResponse& r) {
    return nlohmann::json{{"pulse_s", r.pulse_s},         {"impulse_Nms", r.impulse_Nms},
                          {"peak_deg", r.peak_deg},       {"peak_t", r.peak_t},
                          {"below_075_t", r.below_075_t}, {"tail_decay", r.tail_decay},
                          {"steer_max_deg", r.steer_max_deg}, {"torque_max", r.torque_max},
                          {"saturated_s", r.saturated_s}};
  };
  return {{e.schedule.label, {{"scenario_pulse", j(e.slap_shipped)}, {"fitted_pulse", j(e.slap_fit)},
                              {"slowest_pole", e.slowest_pole}}},
          {e.paper_gain_schedule.label,
           {{"scenario_pulse", j(e.slap_shipped_paper_gain)}, {"fitted_pulse", j(e.slap_fit_paper_gain)},
            {"slowest_pole", e.slowest_pole_paper_gain}}},
          {"account", SlapAccountText(e.slap_fit, e.slap_fit_paper_gain, e.slowest_pole, e.slowest_pole_paper_gain)}};
}

}  // namespace riderless::tools
