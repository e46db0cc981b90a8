// The simulated bicycle feels a command's latency (issue 26, item 1): a command acts from its
// arrival within the period, the previous torque holding until then. Delay 0 is the step the
// simulator always took, the split is the exact hold of the two pieces, and the paper's slap
// leans further with 9 ms of latency than with none.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "riderless/model/discretize.h"
#include "riderless/model/model_loader.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/scenario.h"
#include "test_gains.h"

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kDt = 0.01;

/// The walking-pace gain, every command taken `latency_us` after its state's sampling.
class DelayedGainSource final : public CommandSource {
 public:
  explicit DelayedGainSource(double latency_us) : k_(testing::WalkingPaceGain()), latency_us_(latency_us) {}
  CommandSample Command(const PlantState& s) override {
    CommandSample c = k_.Command(s);
    c.latency_us = latency_us_;
    return c;
  }

 private:
  FixedGainCommandSource k_;
  double latency_us_;
};

/// x(T) under u_before for the first `tau` seconds, u_after for the rest, at the frozen
/// speed v with the roll torque t_phi: RK4 in fine steps on each piece.
model::Vector4 Rk4TwoPieces(const model::LpvModel& m, double v, model::Vector4 x, double tau,
                            double u_before, double u_after, double t_phi) {
  const model::Matrix4 a = m.A(v);
  auto piece = [&](double length, double u) {
    const int steps = std::max(1, static_cast<int>(std::ceil(length / 1e-6)));
    const double h = length / steps;
    auto f = [&](const model::Vector4& y) -> model::Vector4 { return a * y + m.B() * u + m.E() * t_phi; };
    for (int i = 0; i < steps; ++i) {
      const model::Vector4 k1 = f(x);
      const model::Vector4 k2 = f(x + h / 2 * k1);
      const model::Vector4 k3 = f(x + h / 2 * k2);
      const model::Vector4 k4 = f(x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
  };
  if (tau > 0) piece(tau, u_before);
  piece(kDt - tau, u_after);
  return x;
}

struct SlapPeak {
  double peak = 0, t_peak = 0;
};

SlapPeak RunSlap(double latency_us) {
  const Scenario s = NamedScenario("paper-slap");
  BicycleSimulator sim = MakeSimulator(s, model::PaperPrototype());
  DelayedGainSource source(latency_us);
  RunSummary summary(sim.period());
  PlantLoop loop(sim, source, summary, nullptr, s.duration);
  SlapPeak out;
  while (loop.Tick().ran) {
    if (std::abs(sim.x()(0)) > std::abs(out.peak)) {
      out.peak = sim.x()(0);
      out.t_peak = sim.t();
    }
  }
  EXPECT_FALSE(sim.fallen()) << latency_us << " µs";
  return out;
}

TEST(CommandDelayTest, NoLatencyIsTheWholePeriodHoldBitForBit) {
  // The slap, closed offline by a source that reports 0 µs, against the hold written out
  // from the model: Ad x + Bd sat(u) + Ed mean T_φ at the midpoint speed, period by period.
  const Scenario s = NamedScenario("paper-slap");
  const model::LpvModel m = model::PaperPrototype();
  BicycleSimulator sim = MakeSimulator(s, m);
  DelayedGainSource source(0.0);
  RunSummary summary(kDt);
  PlantLoop loop(sim, source, summary, nullptr, s.duration);
  const RollDisturbance roll(s.disturbances);
  const auto k = testing::WalkingPaceGain();
  model::Vector4 x = s.x0;
  for (std::uint64_t n = 0; loop.Tick().ran; ++n) {
    const double t0 = static_cast<double>(n) * kDt, t1 = static_cast<double>(n + 1) * kDt;
    const model::DiscreteModel d = model::DiscretizeZoh(m, s.speed.At(0.5 * (t0 + t1)), kDt);
    const double u = std::clamp(k[0] * x(0) + k[1] * x(1) + k[2] * x(2) + k[3] * x(3), -1.5, 1.5);
    x = d.Ad * x + d.Bd * u + d.Ed * roll.MeanOver(t0, t1);
    ASSERT_EQ(sim.x(), x) << "period " << n;
    ASSERT_EQ(sim.last_period().command_at, 0.0);
  }
  EXPECT_EQ(sim.periods(), 1050u);
}

TEST(CommandDelayTest, ASplitPeriodIsTheExactHoldOfItsTwoPieces) {
  const model::LpvModel m = model::PaperPrototype();
  const double v = 2.0, t_phi = -3.0;
  const model::Vector4 x0(2 * kDeg, -1 * kDeg, 5 * kDeg, 20 * kDeg);
  for (double tau : {1e-5, 0.0025, 0.005, 0.009, 0.00999}) {
    for (double u_new : {-0.9, 5.0}) {  // 5 N·m: clamped to the limit from its arrival on
      BicycleSimulator sim(m, SpeedProfile::Constant(v), RollDisturbance({{0.0, 1.0, t_phi}}), x0);
      sim.write(0.4);
      sim.write_at(u_new, tau);
      sim.advance();
      const model::Vector4 ref = Rk4TwoPieces(m, v, x0, tau, 0.4, std::clamp(u_new, -1.5, 1.5), t_phi);
      EXPECT_LT((sim.x() - ref).norm(), 1e-12 + 1e-10 * ref.norm()) << "τ " << tau << " u " << u_new;
      EXPECT_EQ(sim.last_period().u_before, 0.4);
      EXPECT_EQ(sim.last_period().u_applied, std::clamp(u_new, -1.5, 1.5));
      EXPECT_EQ(sim.last_period().command_at, tau);
      EXPECT_EQ(sim.last_period().saturated, u_new > 1.5);
    }
  }
}

TEST(CommandDelayTest, TheHeldTorqueIsThePreviousPeriodsLast) {
  // Period 0 ends under 0.7 (arrived at 4 ms); period 1's command at 6 ms: 0.7 holds until
  // then — the same as writing 0.7 at the start of period 1 and −0.2 at 6 ms.
  const model::LpvModel m = model::PaperPrototype();
  const model::Vector4 x0(1 * kDeg, 0, 0, 0);
  BicycleSimulator a(m, SpeedProfile::Constant(1.5), RollDisturbance(), x0);
  BicycleSimulator b(m, SpeedProfile::Constant(1.5), RollDisturbance(), x0);
  a.write_at(0.7, 0.004);
  b.write_at(0.7, 0.004);
  a.advance();
  b.advance();
  a.write_at(-0.2, 0.006);
  b.write(0.7);
  b.write_at(-0.2, 0.006);
  a.advance();
  b.advance();
  EXPECT_EQ(a.x(), b.x());
  EXPECT_EQ(a.last_period().u_before, 0.7);
}

TEST(CommandDelayTest, ALaterCallSupersedesFromItsArrivalAndChangesChain) {
  // 0.3 at 2 ms, then 0.6 at 5 ms, then −0.4 at 4 ms: −0.4 supersedes 0.6 (the last call wins
  // from its arrival on); the period is 0 → 0.3 at 2 ms → −0.4 at 4 ms. Reference: the hold
  // of each piece in turn (exact discretisations over 2, 2 and 6 ms).
  const model::LpvModel m = model::PaperPrototype();
  const model::Vector4 x0(1 * kDeg, 0.5 * kDeg, 0, 0);
  BicycleSimulator sim(m, SpeedProfile::Constant(2.5), RollDisturbance(), x0);
  sim.write_at(0.3, 0.002);
  sim.write_at(0.6, 0.005);
  sim.write_at(-0.4, 0.004);
  sim.advance();
  const model::DiscreteModel d2 = model::DiscretizeZoh(m, 2.5, 0.002);
  const model::DiscreteModel d6 = model::DiscretizeZoh(m, 2.5, 0.006);
  model::Vector4 ref = d2.Ad * x0;
  ref = d2.Ad * ref + d2.Bd * 0.3;
  ref = d6.Ad * ref + d6.Bd * -0.4;
  EXPECT_LT((sim.x() - ref).norm(), 1e-13);
  EXPECT_EQ(sim.last_period().u_before, 0.0);
  EXPECT_EQ(sim.last_period().command_at, 0.002);
  EXPECT_EQ(sim.last_period().u_applied, -0.4);
  EXPECT_EQ(sim.last_valid_torque(), -0.4);
}

TEST(CommandDelayTest, ACommandArrivingAfterThePeriodActsFromTheNextStart) {
  // Latency ≥ the period: the held torque over the whole period, the command from the next
  // period's start — exactly as if it had been written then.
  const model::LpvModel m = model::PaperPrototype();
  const model::Vector4 x0(1 * kDeg, 0, 0, 0);
  BicycleSimulator late(m, SpeedProfile::Constant(2.0), RollDisturbance(), x0);
  BicycleSimulator ref(m, SpeedProfile::Constant(2.0), RollDisturbance(), x0);
  late.write(0.1);
  ref.write(0.1);
  late.advance();
  ref.advance();
  late.write_at(0.5, 0.012);
  late.advance();
  ref.advance();
  EXPECT_EQ(late.x(), ref.x());
  EXPECT_EQ(late.last_period().u_applied, 0.1);
  ref.write(0.5);
  late.advance();
  ref.advance();
  EXPECT_EQ(late.x(), ref.x());
  // A negative or unknown delay is none.
  for (double d : {-0.003, std::nan("")}) {
    BicycleSimulator a(m, SpeedProfile::Constant(2.0), RollDisturbance(), x0);
    BicycleSimulator b(m, SpeedProfile::Constant(2.0), RollDisturbance(), x0);
    a.write_at(0.5, d);
    b.write(0.5);
    a.advance();
    b.advance();
    EXPECT_EQ(a.x(), b.x()) << d;
  }
}

TEST(CommandDelayTest, TheSlapLeansFurtherWithLatency) {
  const SlapPeak p0 = RunSlap(0), p5 = RunSlap(5000), p9 = RunSlap(9000);
  std::printf("paper-slap, walking-pace gain, offline: roll peak %.3f° at %.2f s (0 ms), "
              "%.3f° at %.2f s (5 ms), %.3f° at %.2f s (9 ms)\n",
              p0.peak / kDeg, p0.t_peak, p5.peak / kDeg, p5.t_peak, p9.peak / kDeg, p9.t_peak);
  EXPECT_GT(std::abs(p5.peak), std::abs(p0.peak) + 0.01 * kDeg);
  EXPECT_GT(std::abs(p9.peak), std::abs(p5.peak) + 0.01 * kDeg);
}

TEST(CommandDelayTest, ASplitPeriodDoesNotAllocate) {
  const Scenario s = NamedScenario("paper-slap");
  BicycleSimulator sim = MakeSimulator(s, model::PaperPrototype());
  DelayedGainSource source(9000);
  RunSummary summary(kDt);
  PlantLoop loop(sim, source, summary, nullptr, s.duration);
  loop.Tick();  // warm-up
  const auto before = testing::AllocationCount();
  while (loop.Tick().ran) {
  }
  EXPECT_EQ(testing::AllocationCount(), before);
  EXPECT_EQ(sim.last_period().command_at, 0.009);
}

}  // namespace
}  // namespace riderless::plant
