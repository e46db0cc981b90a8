#include "riderless/controller/gain_scheduled_controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "riderless/model/discretize.h"
#include "test_schedules.h"

namespace riderless::controller {
namespace {

using testing::ConstantSchedule;

std::unique_ptr<ActiveSchedule> Active(const std::string& id, const gains::RowVector4& k,
                                       double limit = 1.5) {
  return std::make_unique<ActiveSchedule>(ConstantSchedule(id, k, limit), limit);
}

TEST(GainScheduledController, NothingToControlWithBeforeASchedule) {
  GainScheduledController c;
  ControlOutput out;
  EXPECT_FALSE(c.Update({0.1, 0, 0, 0, 2.0}, out));
  EXPECT_EQ(out.torque, 0.0);
}

TEST(GainScheduledController, AppliesUEqualsKTimesX) {
  GainScheduledController c(0);
  c.Publish(Active("a", gains::RowVector4(-30, 2, -5, 0.5)));
  ControlOutput out;
  ASSERT_TRUE(c.Update({0.01, -0.02, 0.03, 0.04, 2.0}, out));
  EXPECT_NEAR(out.torque, -30 * 0.01 + 2 * -0.02 - 5 * 0.03 + 0.5 * 0.04, 1e-12);
  EXPECT_FALSE(out.saturated);
  EXPECT_EQ(out.schedule_id, "a");
  EXPECT_TRUE(out.swapped);
}

TEST(GainScheduledController, SaturatesAtTheActuatorLimitAndFlagsIt) {
  GainScheduledController c(0);
  c.Publish(Active("a", gains::RowVector4(-30, 0, 0, 0)));
  ControlOutput out;
  ASSERT_TRUE(c.Update({0.1, 0, 0, 0, 2.0}, out));
  EXPECT_DOUBLE_EQ(out.torque, -1.5);
  EXPECT_DOUBLE_EQ(out.torque_unsaturated, -3.0);
  EXPECT_TRUE(out.saturated);
}

TEST(GainScheduledController, ClampsSpeedOutsideTheCertifiedRange) {
  GainScheduledController c(0);
  c.Publish(Active("a", gains::RowVector4(-30, 0, 0, 0)));
  ControlOutput out;
  ASSERT_TRUE(c.Update({0.01, 0, 0, 0, 0.1}, out));
  EXPECT_TRUE(out.speed_clamped);
  ASSERT_TRUE(c.Update({0.01, 0, 0, 0, 2.0}, out));
  EXPECT_FALSE(out.speed_clamped);
}

TEST(GainScheduledController, BlendsANewScheduleInWithoutAStep) {
  const int blend = 10;
  GainScheduledController c(blend);
  c.Publish(Active("old", gains::RowVector4(-10, 0, 0, 0)));
  ControlOutput out;
  const ControlInput x{0.05, 0, 0, 0, 2.0};
  ASSERT_TRUE(c.Update(x, out));
  EXPECT_NEAR(out.torque, -0.5, 1e-12);
  c.Reclaim();
  c.Publish(Active("new", gains::RowVector4(-20, 0, 0, 0)));
  double previous = out.torque;
  for (int i = 0; i < blend; ++i) {
    ASSERT_TRUE(c.Update(x, out));
    EXPECT_TRUE(out.blending);
    EXPECT_EQ(out.schedule_id, "new");
    // Monotone, in steps of a tenth of the difference or less.
    EXPECT_LT(out.torque, previous + 1e-12);
    EXPECT_LE(previous - out.torque, 0.5 / blend + 1e-9);
    previous = out.torque;
  }
  ASSERT_TRUE(c.Update(x, out));
  EXPECT_FALSE(out.blending);
  EXPECT_NEAR(out.torque, -1.0, 1e-12);
}

}  // namespace
}  // namespace riderless::controller

namespace riderless::controller {
namespace {

// --predict (issue 26): the state τ after its sampling, the torques already given holding
// each for its stretch — the exact hold over the pieces, as the plant applies them.
TEST(GainScheduledController, PredictsOverTheLatencyWithTheTorquesAlreadyGiven) {
  const gains::RowVector4 k(-10, 2, -1, 0.5);
  GainScheduledController c(0, 0.01);
  c.Publish(Active("p", k));
  ControlOutput out;
  // Three updates give three torques (newest last): u1, u2, u3.
  double u[3];
  const ControlInput states[3] = {{0.01, 0, 0, 0, 2.0}, {0.02, 0, 0, 0, 2.0}, {-0.01, 0, 0, 0, 2.0}};
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(c.Update(states[i], out));
    u[i] = out.torque;
  }
  const model::LpvModel m = model::PaperPrototype();
  const model::Vector4 x(0.02, 0.01, -0.03, 0.04);
  EXPECT_EQ(c.Predict(m, x, 2.0, 0.0), x);
  // τ = 25 ms: u1 (given 3 updates ago) for 5 ms, then u2 and u3 for a period each.
  const model::DiscreteModel part = model::DiscretizeZoh(m, 2.0, 0.005);
  const model::DiscreteModel whole = model::DiscretizeZoh(m, 2.0, 0.01);
  model::Vector4 want = part.Ad * x + part.Bd * u[0];
  want = whole.Ad * want + whole.Bd * u[1];
  want = whole.Ad * want + whole.Bd * u[2];
  EXPECT_LT((c.Predict(m, x, 2.0, 0.025) - want).norm(), 1e-12);
  // Beyond the history: nothing given is zero torque.
  const model::Vector4 far = c.Predict(m, x, 2.0, 0.06);
  EXPECT_TRUE(far.allFinite());
  // A hostile horizon (a plant reporting 31 years of latency) is cut to the history.
  EXPECT_EQ(c.Predict(m, x, 2.0, 1e9), c.Predict(m, x, 2.0, 0.32));
  EXPECT_EQ(c.Predict(m, x, 2.0, std::nan("")), x);
  // Update with a horizon acts on the predicted state.
  ControlInput in = {0.02, 0.01, -0.03, 0.04, 2.0, 0.0};
  GainScheduledController plain(0, 0.01);
  plain.Publish(Active("p", k));
  ASSERT_TRUE(plain.Update(in, out));
  const double at_sample = out.torque_unsaturated;
  in.predict_s = 0.02;
  GainScheduledController predicting(0, 0.01);
  predicting.Publish(Active("p", k));
  ASSERT_TRUE(predicting.Update(in, out));
  const model::Vector4 y = model::DiscretizeZoh(m, 2.0, 0.01).Ad *
                           (model::DiscretizeZoh(m, 2.0, 0.01).Ad * x);  // no torque given yet
  EXPECT_NEAR(out.torque_unsaturated, k.dot(y), 1e-12);
  EXPECT_NE(out.torque_unsaturated, at_sample);
}

}  // namespace
}  // namespace riderless::controller

namespace riderless::controller {
namespace {

// A schedule designed for a delay (issue 26): its held gains act on the torques this law gave
// the last updates, u_k = K x_k + Σ held_i u_{k−i}; --predict adds nothing on top of them.
TEST(GainScheduledController, FeedsBackTheCommandsInFlightOfADesignForADelay) {
  gains::GainSchedule s = testing::ConstantSchedule("held", gains::RowVector4(-10, 0, 0, 0));
  s.interpolation = gains::Interpolation::kLinearK;
  s.held = {{0.5, -0.25}, {0.5, -0.25}};
  GainScheduledController c(0, 0.01);
  c.Publish(std::make_unique<ActiveSchedule>(s, 1.5));
  ControlOutput out;
  ASSERT_TRUE(c.Update({0.01, 0, 0, 0, 2.0}, out));
  const double u1 = -0.1;
  EXPECT_NEAR(out.torque, u1, 1e-12);
  ASSERT_TRUE(c.Update({0.02, 0, 0, 0, 2.0}, out));
  const double u2 = -0.2 + 0.5 * u1;
  EXPECT_NEAR(out.torque, u2, 1e-12);
  ControlInput in{-0.01, 0, 0, 0, 2.0};
  in.predict_s = 0.025;
  ASSERT_TRUE(c.Update(in, out));
  EXPECT_NEAR(out.torque, 0.1 + 0.5 * u2 - 0.25 * u1, 1e-12);
}

// A swap from a plain schedule to one for a delay blends the held gains in like K: no step.
TEST(GainScheduledController, BlendsTheHeldGainsInOnASwap) {
  GainScheduledController c(4, 0.01);
  c.Publish(Active("plain", gains::RowVector4(-10, 0, 0, 0)));
  ControlOutput out;
  const ControlInput x{0.01, 0, 0, 0, 2.0};
  ASSERT_TRUE(c.Update(x, out));
  ASSERT_TRUE(c.Update(x, out));
  gains::GainSchedule s = testing::ConstantSchedule("held", gains::RowVector4(-10, 0, 0, 0));
  s.interpolation = gains::Interpolation::kLinearK;
  s.held = {{0.8}, {0.8}};
  c.Reclaim();
  c.Publish(std::make_unique<ActiveSchedule>(s, 1.5));
  // −0.1 before; unblended the first update would jump by 0.8 × −0.1 = 0.08 N·m, blended the
  // steps are 0.016, 0.021, 0.029 and 0.040 N·m.
  double previous = out.torque;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(c.Update(x, out));
    EXPECT_TRUE(out.blending);
    EXPECT_LE(std::abs(out.torque - previous), 0.05) << i;
    previous = out.torque;
  }
  ASSERT_TRUE(c.Update(x, out));
  EXPECT_FALSE(out.blending);
}

}  // namespace
}  // namespace riderless::controller
