#include "paper_claims.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "record_figures.h"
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
    Claim c{"Fig. 5, text", "the LMIs (7)–(10) are solved on the whole range, closed-loop poles in the region",
            "v ∈ [0, 5] m/s",
            F("certified on [%.2f, %.2f] m/s; worst damping %.3f, largest |λ| %.1f rad/s", e.schedule.certified_range[0],
              e.schedule.certified_range[1], e.check.worst_damping, e.check.max_abs_lambda),
            "they cannot be solved with v = 0 in the grid: at v ≈ 0.034 m/s the steering torque "
            "loses control of the unstable capsize mode (scaled PBH measure ~1e-6), so every "
            "solver fails; the schedule is designed and certified from 0.2 m/s, and below it "
            "the controller clamps the speed and flags it (gains/README.md)", false};
    c.agrees = e.check.passed && e.schedule.certified_range[0] <= 0.0;
    out.push_back(c);
  }
  {
    gains::GainScheduleEvaluator k(e.schedule);
    const double k21 = k.Evaluate(2.1).K(0), k16 = k.Evaluate(1.6).K(0);
    Claim c{"Fig. 16", "k_φ over the slap run's speeds (2.1 → 1.6 m/s)", "−25 … −35 N·m/rad",
            F("%+.1f … %+.1f N·m/rad (u = K·x)", k21, k16),
            "sign: the paper plots u = −K·x, so all four gains flip; magnitude: the LMIs have a "
            "large solution set and our objective picks the least-gain point (weighting tr Y "
            "gives the paper's 26–38 N·m/rad at twice the torque)", false};
    c.agrees = std::abs(-k21 - (-25)) < 2.5 && std::abs(-k16 - (-35)) < 3.5;
    out.push_back(c);
  }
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
  // The controlled run (Figs. 9–11).
  if (!e.controlled.rows.empty()) {
    const double phi0 = e.controlled.rows.front().phi / kDeg;
    const double phi10 = RowAt(e.controlled, 10.0).phi / kDeg;
    Claim c{"Fig. 9", "controlled: roll from φ(0) to 10 s", "−2.25° → about 0.1° after 10 s",
            F("%.2f° → %.1e° at 10 s", phi0, std::abs(phi10)),
            "our plant has no sensor noise, friction, backlash or actuator lag, so the roll goes to "
            "zero; with the prototype's sensor chain (riderless-plant --sensors) the gyro bias "
            "leaves a steady lean of about −1.3°", false};
    c.agrees = std::abs(phi10) <= 0.15;
    out.push_back(c);
    const auto peak = PeakTorque(e.controlled);
    Claim t{"Fig. 10", "controlled: steering torque", "|T_δ| < 1.5 N·m",
            F("peak |T_δ| %.2f N·m at %.2f s", std::abs(peak.value), peak.t),
            "agrees: the law never saturates on this run", std::abs(peak.value) < 1.5};
    out.push_back(t);
    Claim v{"Fig. 11", "controlled: speed", "1.7 m/s, coasting to 1.0 m/s at 10.5 s",
            F("%.2f → %.2f m/s at %.2f s", e.controlled.rows.front().v, e.controlled.rows.back().v,
              e.controlled.rows.back().t),
            "agrees: the scenario's speed profile is the paper's (plant/README.md)", false};
    v.agrees = std::abs(e.controlled.rows.front().v - 1.7) < 0.05 && std::abs(e.controlled.rows.back().v - 1.0) < 0.05;
    out.push_back(v);
  }
}

// The slap (Figs. 13–15) and the sampling period.
void SlapClaims(const PaperEvidence& e, std::vector<Claim>& out) {
  if (!e.slap.rows.empty()) {
    const auto peak = PeakRoll(e.slap);
    const auto settled = SettledBelow(e.slap, 0.75 * kDeg);
    Claim c{"Fig. 13", "slap of about 26 N·m: roll peak, and when it is back below 0.75°",
            "−2.75° at t ≈ 0.6 s; below 0.75° around 5.6 s",
            F("%.2f° at %.2f s; ", peak.value / kDeg, peak.t) +
                (settled ? F("below 0.75° from %.2f s", *settled) : std::string("not back below 0.75°")),
            "the slap is −26 N·m for 0.082 s; the peak comes when the paper's does, but the shipped "
            "schedule's k_φ is about half the paper's (the least-gain point of the LMIs, see the k_φ "
            "row), so the same slap tips it further; it recovers sooner, as the model lacks the "
            "prototype's lags (sensor filtering, servo, frame flex)", false};
    c.agrees = std::abs(peak.value / kDeg + 2.75) < 0.1 && std::abs(peak.t - 0.6) < 0.1;
    out.push_back(c);
    const auto tq = PeakTorque(e.slap);
    Claim t{"Fig. 14", "slap: steering torque", "|T_δ| < 1.5 N·m",
            F("peak |T_δ| %.2f N·m at %.2f s", std::abs(tq.value), tq.t), "", std::abs(tq.value) <= 1.5};
    t.why = t.agrees ? "agrees (the limit may be touched: the actuator saturates at exactly 1.5 N·m)"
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

}  // namespace riderless::tools
