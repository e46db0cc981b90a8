#include "riderless/controller/gain_scheduled_controller.h"

#include <gtest/gtest.h>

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
