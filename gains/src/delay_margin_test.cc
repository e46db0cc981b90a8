// The delay margin (issue 26, item 3): the split-period discretisation against closed forms,
// the margin against a case solved by hand, against the figures issue 26 reports for the
// shipped schedule, and against a direct time simulation of the delayed loop (the continuous
// plant by RK4 at 0.1 ms, each command applied τ after its sample) — none of which uses the
// discretisation under test.

#include "riderless/gains/delay_margin.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/held_input_design.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/model/discretize.h"

namespace riderless::gains {
namespace {

const char* kShipped = RIDERLESS_GAINS_SCHEDULES "/paper-prototype.json";
constexpr double kT = 0.01;
constexpr double kPi = 3.14159265358979323846;

const GainSchedule& Shipped() {
  static const GainSchedule s = ParseGainScheduleFile(kShipped);
  return s;
}

// The reported figures for the shipped schedule, computed once (about half a second).
const std::vector<DelayMarginAt>& ShippedMargins() {
  static const std::vector<DelayMarginAt> m = ScheduleDelayMargin(Shipped(), Shipped().model);
  return m;
}

const DelayMarginAt& ShippedAt(double v) {
  const auto& m = ShippedMargins();
  return *std::min_element(m.begin(), m.end(), [v](const auto& a, const auto& b) {
    return std::abs(a.v - v) < std::abs(b.v - v);
  });
}

RowVector4 ShippedK(double v) { return GainScheduleEvaluator(Shipped()).Evaluate(v).K; }

// The sampled loop simulated in continuous time: RK4 at step h on ẋ = A x + B u, a sample every
// T; the command of sample k is K x_k (saturated at ±limit when limit > 0) and acts from
// k·T + τ (τ rounded to a whole step) until the next command acts. The commands of the first
// `lost` samples never arrive, so the torque stays at 0 until then.
struct TimeRun {
  std::vector<double> norm_at_sample;  // |x_k|
  double max_abs_roll = 0.0;           // over every step, rad
};

TimeRun SimulateDelayedLoop(const Matrix4& a, const Vector4& b, const RowVector4& k, double tau,
                            double duration, double limit = 0.0, int lost = 0, double h = 1e-4,
                            const std::vector<double>& held = {}) {
  const int per_sample = static_cast<int>(std::lround(kT / h));
  const long delay_steps = std::lround(tau / h);
  const long steps = std::lround(duration / h);
  Vector4 x(-2.25 * kPi / 180.0, 0.0, 0.0, 0.0);
  double u = 0.0;
  std::deque<std::pair<long, double>> in_flight;  // (step it acts from, torque)
  std::deque<double> sent;  // the controller's own last commands, newest first (held gains)
  TimeRun run;
  for (long i = 0; i < steps; ++i) {
    if (i % per_sample == 0) {
      run.norm_at_sample.push_back(x.norm());
      const long sample = i / per_sample;
      double cmd = k * x;
      for (std::size_t j = 0; j < held.size() && j < sent.size(); ++j) cmd += held[j] * sent[j];
      if (limit > 0) cmd = std::clamp(cmd, -limit, limit);
      sent.push_front(cmd);
      if (sample >= lost) in_flight.push_back({i + delay_steps, cmd});
    }
    while (!in_flight.empty() && in_flight.front().first <= i) {
      u = in_flight.front().second;
      in_flight.pop_front();
    }
    auto f = [&](const Vector4& s) -> Vector4 { return a * s + b * u; };
    const Vector4 k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    run.max_abs_roll = std::max(run.max_abs_roll, std::abs(x(0)));
  }
  return run;
}

// ln of the growth per sample of the slowest mode: the peak |x| of the last `window` samples
// against that of the `window` samples ending half way (the fast modes have died out by then).
double GrowthPerSample(const TimeRun& r, int window) {
  const auto& n = r.norm_at_sample;
  const size_t end = n.size(), mid = n.size() / 2;
  const double late = *std::max_element(n.begin() + static_cast<long>(end - window), n.end());
  const double early = *std::max_element(n.begin() + static_cast<long>(mid - window),
                                         n.begin() + static_cast<long>(mid));
  return std::log(late / early) / static_cast<double>(end - mid);
}

TEST(DelayMarginTest, WithoutDelayItIsTheZeroOrderHoldModel) {
  const model::LpvModel m = model::PaperPrototype();
  for (double v : {0.5, 2.0, 4.5}) {
    const DelayedDiscretization d = DiscretizeDelayed(m.A(v), m.B(), kT, 0.0);
    const model::DiscreteModel zoh = model::DiscretizeZoh(m, v, kT);
    EXPECT_LT((d.Phi - zoh.Ad).norm(), 1e-12 * zoh.Ad.norm()) << v;
    EXPECT_LT((d.Gamma0 - zoh.Bd).norm(), 1e-12 * zoh.Bd.norm()) << v;
    EXPECT_EQ(d.Gamma1.norm(), 0.0) << v;
  }
}

// Diagonal A: every entry has the scalar closed form Γ₀ = (e^{a(T−τ_f)} − 1)/a,
// Γ₁ = e^{a(T−τ_f)}(e^{aτ_f} − 1)/a (B = 1), and the two add up to the whole period's Γ.
TEST(DelayMarginTest, SplitPeriodIntegralsMatchTheScalarClosedForm) {
  const Vector4 diag(-3.0, -0.5, 0.7, 4.0);
  const Matrix4 a = diag.asDiagonal();
  const Vector4 b = Vector4::Ones();
  const double tau_f = 0.0037;
  const DelayedDiscretization d = DiscretizeDelayed(a, b, kT, tau_f);
  for (int i = 0; i < 4; ++i) {
    const double ai = diag(i), late = kT - tau_f;
    EXPECT_NEAR(d.Phi(i, i), std::exp(ai * kT), 1e-14);
    EXPECT_NEAR(d.Gamma0(i), std::expm1(ai * late) / ai, 1e-15) << i;
    EXPECT_NEAR(d.Gamma1(i), std::exp(ai * late) * std::expm1(ai * tau_f) / ai, 1e-15) << i;
    EXPECT_NEAR(d.Gamma0(i) + d.Gamma1(i), std::expm1(ai * kT) / ai, 1e-15) << i;
  }
  EXPECT_THROW(DiscretizeDelayed(a, b, kT, kT), std::invalid_argument);
  EXPECT_THROW(DiscretizeDelayed(a, b, kT, -1e-6), std::invalid_argument);
}

// The held inputs are in the state: τ = d·T + τ_f gives 4 + d + 1 states; a whole number of
// periods is the τ_f = 0 loop (not τ_f ≈ T), and the spectrum is continuous across it.
TEST(DelayMarginTest, ClosedLoopCarriesTheHeldInputs) {
  const model::LpvModel m = model::PaperPrototype();
  const RowVector4 k = ShippedK(1.6);
  EXPECT_EQ(DelayedClosedLoop(m.A(1.6), m.B(), k, kT, 0.0).rows(), 5);
  EXPECT_EQ(DelayedClosedLoop(m.A(1.6), m.B(), k, kT, 0.025).rows(), 7);
  EXPECT_EQ(DelayedClosedLoop(m.A(1.6), m.B(), k, kT, 0.02).rows(), 7);
  EXPECT_EQ(DelayedClosedLoop(m.A(1.6), m.B(), k, kT, 0.0199999).rows(), 6);
  EXPECT_NEAR(DelayedSpectralRadius(m.A(1.6), m.B(), k, kT, 0.0199999999),
              DelayedSpectralRadius(m.A(1.6), m.B(), k, kT, 0.02), 1e-6);
}

// By hand: an integrator ẋ₁ = u with u = −150·x₁ (the other states decay on their own) and the
// command τ_f < T late: x_{k+1} = (1 − 150(T − τ_f)) x_k − 150 τ_f x_{k−1}. Jury's test on
// z² − (1 − 150(T − τ_f)) z + 150 τ_f: stable exactly while 150 τ_f < 1 (the other two
// conditions, 150 T > 0 and 2 − 150 T + 300 τ_f > 0, always hold): the margin is 1/150 s.
TEST(DelayMarginTest, IntegratorLoopHasTheMarginOfJurysTest) {
  const Matrix4 a = Vector4(0.0, -1.0, -1.0, -1.0).asDiagonal();
  const Vector4 b(1.0, 0.0, 0.0, 0.0);
  const RowVector4 k(-150.0, 0.0, 0.0, 0.0);
  const std::optional<double> margin = DelayMargin(a, b, k);
  ASSERT_TRUE(margin.has_value());
  EXPECT_LE(*margin, 1.0 / 150.0);
  EXPECT_GT(*margin, 1.0 / 150.0 - 1e-4);  // the bisection's resolution
  // An open loop that is stable on its own with no feedback is stable at every delay.
  DelayMarginOptions o;
  o.max_delay_s = 0.05;
  EXPECT_FALSE(DelayMargin(-Matrix4::Identity(), b, RowVector4::Zero(), o).has_value());
  // An unstable undelayed loop has no margin.
  EXPECT_EQ(DelayMargin(a, b, RowVector4(150.0, 0, 0, 0)), 0.0);
}

// Issue 26's independent computation for the shipped schedule: stable up to about 100 ms of
// command delay at 0.5 m/s, 120 ms at 1.6 m/s, 140 ms at 2.1 m/s and 190–230 ms at 3–5 m/s.
TEST(DelayMarginTest, ShippedScheduleMatchesTheIssuesFigures) {
  const model::LpvModel& m = Shipped().model;
  auto margin_ms = [&](double v) { return DelayMargin(m.A(v), m.B(), ShippedK(v)).value() * 1e3; };
  EXPECT_NEAR(margin_ms(0.5), 100.0, 5.0);
  EXPECT_NEAR(margin_ms(1.6), 120.0, 6.0);
  EXPECT_NEAR(margin_ms(2.1), 140.0, 7.0);
  for (double v : {3.0, 3.5, 4.0, 4.5, 5.0}) {
    EXPECT_GE(margin_ms(v), 190.0) << v;
    EXPECT_LE(margin_ms(v), 230.0) << v;
  }
}

// The issue's time simulation at 1.6 m/s: it decays with 115 ms and diverges with 130 ms.
TEST(DelayMarginTest, IssuesTimeSimulationAtOnePointSix) {
  const model::LpvModel& m = Shipped().model;
  const RowVector4 k = ShippedK(1.6);
  EXPECT_LT(GrowthPerSample(SimulateDelayedLoop(m.A(1.6), m.B(), k, 0.115, 30.0), 500), 0.0);
  EXPECT_GT(GrowthPerSample(SimulateDelayedLoop(m.A(1.6), m.B(), k, 0.130, 30.0), 500), 0.0);
}

// The reported delay_ms against the time simulation at three grid speeds: 2.5 % below it the
// simulated loop decays, 2.5 % above it grows, each at the rate the discrete model's spectral
// radius predicts (within 5 %; measured: 0.1–0.5 %, the peak of a 10 s window being an
// envelope sampled every 10 ms).
TEST(DelayMarginTest, ReportedMarginAgreesWithTimeSimulation) {
  const model::LpvModel& m = Shipped().model;
  for (double v : {0.5, 1.6, 4.0}) {
    const DelayMarginAt& at = ShippedAt(v);
    ASSERT_TRUE(at.delay_ms.has_value()) << at.v;
    const RowVector4 k = GainScheduleEvaluator(Shipped()).Evaluate(at.v).K;
    for (double side : {-1.0, 1.0}) {
      // A multiple of the simulation's 0.1 ms step.
      const double tau = std::round(*at.delay_ms * (1.0 + side * 0.025) * 10.0) * 1e-4;
      const double predicted = std::log(DelayedSpectralRadius(m.A(at.v), m.B(), k, kT, tau));
      const double simulated =
          GrowthPerSample(SimulateDelayedLoop(m.A(at.v), m.B(), k, tau, 120.0), 1000);
      EXPECT_EQ(simulated > 0, side > 0) << "v " << at.v << " tau " << tau << " simulated "
                                         << simulated << " predicted " << predicted;
      EXPECT_NEAR(simulated, predicted, 0.05 * std::abs(predicted)) << "v " << at.v << " tau " << tau;
    }
  }
}

// A design for a delay (held_input_design.h): its margin, with the commands in flight fed
// back, against the time simulation as above (2.5 % below decays, 2.5 % above grows).
TEST(DelayMarginTest, HeldGainsMarginAgreesWithTimeSimulation) {
  const model::LpvModel m = model::PaperPrototype();
  HeldInputDesignOptions o;
  o.delay_s = 0.06;
  o.delay_step_s = 0.01;
  const HeldInputDesign d = DesignHeldInputFeedback(m, {1.0, 1.7}, o);
  for (const HeldInputGains& g : d.gains) {
    const double margin = DelayMargin(m.A(g.v), m.B(), g.k, g.held, {}).value();
    for (double side : {-1.0, 1.0}) {
      const double tau = std::round(margin * (1.0 + side * 0.025) * 1e4) * 1e-4;
      const double simulated = GrowthPerSample(
          SimulateDelayedLoop(m.A(g.v), m.B(), g.k, tau, 120.0, 0.0, 0, 1e-4, g.held), 1000);
      EXPECT_EQ(simulated > 0, side > 0) << "v " << g.v << " tau " << tau << " margin " << margin;
    }
  }
}

// lost_periods against the time simulation with saturation: N lost commands from φ0 = −2.25°
// recover (|φ| < 30° throughout, |x| below 1e-3 of its start within 30 s), N + 1 do not.
TEST(DelayMarginTest, LostPeriodsAgreeWithTimeSimulation) {
  const model::LpvModel& m = Shipped().model;
  const double limit = Shipped().design.actuator_limit;
  for (double v : {1.0, 1.6, 2.5}) {
    const DelayMarginAt& at = ShippedAt(v);
    ASSERT_TRUE(at.lost_periods.has_value()) << at.v;
    ASSERT_GT(*at.lost_periods, 0) << at.v;
    const RowVector4 k = GainScheduleEvaluator(Shipped()).Evaluate(at.v).K;
    auto recovers = [&](int lost) {
      const TimeRun r = SimulateDelayedLoop(m.A(at.v), m.B(), k, 0.0, 30.0, limit, lost);
      const double x0 = r.norm_at_sample.front();
      return r.max_abs_roll < 30.0 * kPi / 180.0 &&
             *std::min_element(r.norm_at_sample.begin(), r.norm_at_sample.end()) < 1e-3 * x0;
    };
    EXPECT_TRUE(recovers(*at.lost_periods)) << at.v;
    EXPECT_FALSE(recovers(*at.lost_periods + 1)) << at.v;
  }
}

// Where the torque the gains ask for is far beyond the actuator, the saturated loop does not
// recover from φ0 even with no command lost (−1); with an unlimited actuator it does.
TEST(DelayMarginTest, LostPeriodsIsMinusOneWhereSaturationAloneLosesTheBicycle) {
  const model::LpvModel& m = Shipped().model;
  EXPECT_EQ(ShippedAt(0.2).lost_periods, -1);
  const RowVector4 k = ShippedK(0.2);
  EXPECT_GT(std::abs(k(0)) * 2.25 * kPi / 180.0, 5 * Shipped().design.actuator_limit);
  const std::optional<int> unlimited = LostPeriods(m.A(0.2), m.B(), k, 1e9);
  EXPECT_TRUE(!unlimited.has_value() || *unlimited >= 0);
  // A plant that is stable on its own recovers from any run of losses (beyond the cap).
  EXPECT_FALSE(LostPeriods(-Matrix4::Identity(), m.B(), RowVector4::Zero(), 1.5).has_value());
}

TEST(DelayMarginTest, OneEntryPerGridSpeedInTheCertifiedRange) {
  GainSchedule s = Shipped();
  ASSERT_EQ(ShippedMargins().size(), s.speeds.size());  // certified on the whole grid
  s.certified_range = {1.0, 2.0};
  DelayMarginOptions o;
  o.max_lost_periods = 5;
  const std::vector<DelayMarginAt> m = ScheduleDelayMargin(s, s.model, o);
  const auto inside = std::count_if(s.speeds.begin(), s.speeds.end(),
                                    [](double v) { return v >= 1.0 && v <= 2.0; });
  ASSERT_EQ(static_cast<long>(m.size()), inside);
  for (const DelayMarginAt& e : m) {
    EXPECT_GE(e.v, 1.0);
    EXPECT_LE(e.v, 2.0);
    EXPECT_TRUE(e.delay_ms.has_value());
  }
}

TEST(DelayMarginTest, TheCheckCarriesItWhenAsked) {
  const GainSchedule& s = Shipped();
  EXPECT_TRUE(CheckSchedule(s, s.model).delay_margin.empty());  // off by default
  CheckOptions o;
  o.delay_margin = true;
  o.phi0_deg = -1.0;
  const CheckReport r = CheckSchedule(s, s.model, o);
  ASSERT_EQ(r.delay_margin.size(), ShippedMargins().size());
  EXPECT_EQ(r.delay_margin_options.phi0_deg, -1.0);  // the check's φ0
  for (size_t i = 0; i < r.delay_margin.size(); ++i) {
    EXPECT_EQ(r.delay_margin[i].delay_ms, ShippedMargins()[i].delay_ms);  // φ0 does not enter
  }
  // A smaller initial roll is easier to recover from.
  EXPECT_GE(r.delay_margin[30].lost_periods.value_or(1000),
            ShippedMargins()[30].lost_periods.value_or(1000));
  const std::string text = FormatCheckReport(r);
  EXPECT_NE(text.find("delay margin"), std::string::npos) << text;
  EXPECT_NE(text.find("lost periods"), std::string::npos) << text;
}

TEST(DelayMarginTest, RejectsOptionsOutOfRange) {
  const Matrix4 a = -Matrix4::Identity();
  const Vector4 b = Vector4::Ones();
  DelayMarginOptions o;
  o.resolution_s = 0.0;
  EXPECT_THROW(DelayMargin(a, b, RowVector4::Zero(), o), std::invalid_argument);
  o = {};
  o.max_lost_periods = 5000;  // 50 s of losses, longer than the 30 s to recover in
  EXPECT_THROW(LostPeriods(a, b, RowVector4::Zero(), 1.5, o), std::invalid_argument);
  EXPECT_THROW(LostPeriods(a, b, RowVector4::Zero(), 0.0), std::invalid_argument);
  EXPECT_THROW(DelayedClosedLoop(a, b, RowVector4::Zero(), kT, -0.001), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::gains
