#include "riderless/plant/roll_disturbance.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

TEST(RollDisturbanceTest, PeriodMeanKeepsTheImpulse) {
  const RollDisturbance d({{0.005, 0.067, -26.0}});
  double impulse = 0.0;
  for (int k = 0; k < 20; ++k) impulse += d.MeanOver(0.01 * k, 0.01 * (k + 1)) * 0.01;
  EXPECT_NEAR(impulse, -26.0 * 0.067, 1e-12);
  EXPECT_NEAR(d.MeanOver(0.0, 0.01), -26.0 * 0.5, 1e-9);  // half the first period
  EXPECT_EQ(d.At(0.004), 0.0);
  EXPECT_EQ(d.At(0.01), -26.0);
  EXPECT_EQ(d.At(0.0721), 0.0);
}

TEST(RollDisturbanceTest, OverlappingPulsesAdd) {
  const RollDisturbance d({{0.0, 1.0, 2.0}, {0.5, 1.0, 3.0}});
  EXPECT_DOUBLE_EQ(d.At(0.7), 5.0);
  EXPECT_DOUBLE_EQ(d.MeanOver(0.0, 2.0), (2.0 + 3.0) / 2.0);
}

TEST(RollDisturbanceTest, RejectsBadPulsesNamingThem) {
  try {
    RollDisturbance({{0, 1, 1}, {1.0, 0.0, 5.0}}, "s.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: disturbance 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("duration > 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RollDisturbance({{-1, 1, 1}}), std::invalid_argument);
}

}  // namespace
}  // namespace riderless::plant
