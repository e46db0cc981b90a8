#include "riderless/plant/bicycle_simulator.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "riderless/model/model_loader.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/scenario.h"
#include "test_gains.h"

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct RunOutcome {
  RunSummary summary{0.01};
  double peak = 0.0, t_peak = 0.0, t_20deg = -1.0;
};

RunOutcome RunScenario(const Scenario& s, CommandSource& source, SimulatorConfig config = {}) {
  BicycleSimulator sim = MakeSimulator(s, model::PaperPrototype(), config);
  RunOutcome out;
  PlantLoop loop(sim, source, out.summary, nullptr, s.duration);
  while (loop.Tick().ran) {
    const PeriodRecord& r = sim.last_period();
    if (std::abs(r.x[0]) > std::abs(out.peak)) {
      out.peak = r.x[0];
      out.t_peak = r.t;
    }
    if (out.t_20deg < 0 && std::abs(r.x[0]) >= 20 * kDeg) out.t_20deg = r.t;
  }
  loop.Finish();
  return out;
}

TEST(BicycleSimulatorTest, TestGainStabilisesThePaperRunsSpeeds) {
  const model::LpvModel m = model::PaperPrototype();
  const auto k = testing::WalkingPaceGain();
  const Eigen::RowVector4d kr(k[0], k[1], k[2], k[3]);
  for (double v = 0.95; v <= 3.0; v += 0.05) {
    Eigen::EigenSolver<model::Matrix4> es(m.A(v) + m.B() * kr);
    EXPECT_LT(es.eigenvalues().real().maxCoeff(), -0.5) << "v = " << v;
  }
}

TEST(BicycleSimulatorTest, UncontrolledBicycleFalls) {
  // Fig. 8: pushed to 3 m/s, released, ~20° after ~3.5 s, then falls.
  ZeroCommandSource none;
  const RunOutcome r = RunScenario(NamedScenario("paper-uncontrolled"), none);
  EXPECT_TRUE(r.summary.fallen());
  EXPECT_NEAR(r.t_20deg, 3.5, 0.1);
  EXPECT_LT(r.summary.t_end(), 4.0);
  EXPECT_GE(std::abs(r.summary.phi_final()), kDefaultFallAngle);
  EXPECT_EQ(r.summary.u_max_abs(), 0.0);
}

TEST(BicycleSimulatorTest, ControlledBicycleSettles) {
  // Figs. 9-10: from −2.25° at 1.7 → 1.0 m/s; upright, ~0.1° after 10 s, |u| < 1.5 N·m.
  FixedGainCommandSource k(testing::WalkingPaceGain());
  const RunOutcome r = RunScenario(NamedScenario("paper-controlled"), k);
  EXPECT_FALSE(r.summary.fallen());
  EXPECT_NEAR(r.summary.t_end(), 10.5, 1e-9);
  EXPECT_LT(std::abs(r.summary.phi_final()), 0.2 * kDeg);
  EXPECT_LT(r.summary.u_max_abs(), 1.5);
  EXPECT_EQ(r.summary.saturated_s(), 0.0);
  EXPECT_NEAR(r.summary.phi_max_abs(), 2.25 * kDeg, 0.2 * kDeg);
}

TEST(BicycleSimulatorTest, SlapResemblesFigure13) {
  FixedGainCommandSource k(testing::WalkingPaceGain());
  const RunOutcome r = RunScenario(NamedScenario("paper-slap"), k);
  EXPECT_FALSE(r.summary.fallen());
  EXPECT_NEAR(r.peak, -2.75 * kDeg, 0.1 * kDeg);
  EXPECT_GT(r.t_peak, 0.2);
  EXPECT_LT(r.t_peak, 0.7);
  EXPECT_LE(r.summary.u_max_abs(), 1.5);  // Fig. 14: at most the servo's limit,
  EXPECT_LT(r.summary.saturated_s(), 0.3);  // and only briefly there
  EXPECT_LT(std::abs(r.summary.phi_final()), 0.75 * kDeg);
}

TEST(BicycleSimulatorTest, SaturatesAtTheActuatorLimit) {
  Scenario s = NamedScenario("paper-controlled");
  s.torque_limit = 0.5;
  std::array<double, 4> gain = testing::WalkingPaceGain();
  FixedGainCommandSource k(gain);
  const RunOutcome r = RunScenario(s, k);
  EXPECT_DOUBLE_EQ(r.summary.u_max_abs(), 0.5);
  EXPECT_GT(r.summary.saturated_s(), 0.0);
}

TEST(BicycleSimulatorTest, BadCommandsNeverReachTheIntegrator) {
  BicycleSimulator sim(model::PaperPrototype(), SpeedProfile::Constant(2.0), RollDisturbance(),
                       model::Vector4::Zero());
  EXPECT_EQ(sim.write(0.3), CommandStatus::kApplied);
  sim.advance();
  EXPECT_EQ(sim.last_period().u_applied, 0.3);
  for (double bad : {std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), -1e3}) {
    EXPECT_EQ(sim.write(bad), CommandStatus::kRejected);
    sim.advance();
    EXPECT_EQ(sim.last_period().u_applied, 0.3) << bad;  // the last valid torque holds
    EXPECT_TRUE(sim.x().allFinite());
  }
  EXPECT_EQ(sim.rejected_commands(), 3u);
  EXPECT_EQ(sim.rejected_bursts(), 1u);
  EXPECT_EQ(sim.write(5.0), CommandStatus::kSaturated);
  sim.advance();
  EXPECT_EQ(sim.last_period().u_applied, 1.5);
  EXPECT_EQ(sim.write(std::nan("")), CommandStatus::kRejected);
  EXPECT_EQ(sim.rejected_bursts(), 2u);
  sim.advance();
  EXPECT_EQ(sim.last_period().u_applied, 1.5);  // clamped last valid (5 N·m)
}

// RK4 of the time-varying system with v(t) from the profile, constant u, fine steps.
model::Vector4 Rk4TimeVarying(const model::LpvModel& m, const SpeedProfile& p, model::Vector4 x,
                              double u, double t_end, int steps) {
  const double h = t_end / steps;
  auto f = [&](double t, const model::Vector4& y) -> model::Vector4 {
    return m.A(p.At(t)) * y + m.B() * u;
  };
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    const model::Vector4 k1 = f(t, x);
    const model::Vector4 k2 = f(t + h / 2, x + h / 2 * k1);
    const model::Vector4 k3 = f(t + h / 2, x + h / 2 * k2);
    const model::Vector4 k4 = f(t + h, x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

TEST(BicycleSimulatorTest, MidpointSpeedTracksTheTimeVaryingSystem) {
  // Open loop for 1 s on the steepest allowed speed change (ρ = 0.5 m/s²): the midpoint-frozen
  // ZOH is second order in dt, the start-frozen one first order.
  const model::LpvModel m = model::PaperPrototype();
  const SpeedProfile p = SpeedProfile::Coasting(3.0, 2.5, 1.0);
  const model::Vector4 x0(1 * kDeg, 0, 0, 0);
  const double u = 0.1;
  const model::Vector4 ref = Rk4TimeVarying(m, p, x0, u, 1.0, 20000);
  double err[2];
  for (int mode = 0; mode < 2; ++mode) {
    SimulatorConfig c;
    c.speed_sampling = mode == 0 ? SimulatorConfig::SpeedSampling::kMidpoint
                                 : SimulatorConfig::SpeedSampling::kStart;
    BicycleSimulator sim(m, p, RollDisturbance(), x0, c);
    sim.write(u);
    for (int k = 0; k < 100; ++k) sim.advance();
    err[mode] = (sim.x() - ref).norm() / ref.norm();
  }
  EXPECT_LT(err[0], 1e-5);  // accepted error of the midpoint rule over 1 s at |v̇| = ρ
  EXPECT_LT(err[0], err[1] / 10);
}

TEST(BicycleSimulatorTest, FallAngleEndsTheRun) {
  SimulatorConfig c;
  c.fall_angle = 10 * kDeg;
  BicycleSimulator sim(model::PaperPrototype(), SpeedProfile::Constant(1.0), RollDisturbance(),
                       model::Vector4(1 * kDeg, 0, 0, 0), c);
  int n = 0;
  while (!sim.fallen() && n < 1000) {
    sim.advance();
    ++n;
  }
  EXPECT_TRUE(sim.fallen());
  EXPECT_TRUE(sim.read().fallen);
  const double t = sim.t();
  sim.advance();  // no-op once fallen
  EXPECT_EQ(sim.t(), t);
}

TEST(BicycleSimulatorTest, RejectsBadConfigNamingTheSetting) {
  auto make = [](SimulatorConfig c) {
    return BicycleSimulator(model::PaperPrototype(), SpeedProfile::Constant(1.0),
                            RollDisturbance(), model::Vector4::Zero(), c);
  };
  SimulatorConfig c;
  c.dt = 0;
  EXPECT_THROW(make(c), std::invalid_argument);
  c = {};
  c.torque_limit = -1;
  try {
    make(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("torque_limit"), std::string::npos);
  }
  c = {};
  c.fall_angle = 2.0;
  EXPECT_THROW(make(c), std::invalid_argument);
}

TEST(BicycleSimulatorTest, StepPathDoesNotAllocate) {
  for (bool sensors : {false, true}) {
    SimulatorConfig c;
    c.sensors.enabled = sensors;
    Scenario s = NamedScenario("paper-slap");
    BicycleSimulator sim = MakeSimulator(s, model::PaperPrototype(), c);
    FixedGainCommandSource k(testing::WalkingPaceGain());
    RunSummary summary(0.01);
    PlantLoop loop(sim, k, summary, nullptr, s.duration);
    loop.Tick();  // warm-up
    const auto before = testing::AllocationCount();
    while (loop.Tick().ran) {
    }
    EXPECT_EQ(testing::AllocationCount(), before) << "sensors " << sensors;
  }
}

}  // namespace
}  // namespace riderless::plant
