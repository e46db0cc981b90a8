#include "riderless/plant/speed_profile.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

void ExpectInvalid(const auto& make, std::initializer_list<const char*> fragments) {
  try {
    make();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    for (const char* f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(SpeedProfileTest, ConstantAndCoasting) {
  const SpeedProfile c = SpeedProfile::Constant(2.0);
  EXPECT_EQ(c.At(0.0), 2.0);
  EXPECT_EQ(c.At(100.0), 2.0);
  EXPECT_EQ(c.SlopeAt(1.0), 0.0);
  const SpeedProfile coast = SpeedProfile::Coasting(1.7, 1.0, 10.5);
  EXPECT_DOUBLE_EQ(coast.At(0.0), 1.7);
  EXPECT_NEAR(coast.At(5.25), 1.35, 1e-12);
  EXPECT_DOUBLE_EQ(coast.At(10.5), 1.0);
  EXPECT_DOUBLE_EQ(coast.At(20.0), 1.0);  // holds after the last point
  EXPECT_NEAR(coast.SlopeAt(3.0), -0.7 / 10.5, 1e-12);
  EXPECT_NEAR(coast.MaxAbsAcceleration(), 0.7 / 10.5, 1e-12);
}

TEST(SpeedProfileTest, PiecewiseLinearInAnyQueryOrder) {
  const SpeedProfile p({{0, 1}, {1, 1.2}, {2, 1.2}, {4, 0.5}});
  EXPECT_NEAR(p.At(3.0), 0.85, 1e-12);
  EXPECT_NEAR(p.At(0.5), 1.1, 1e-12);  // backwards after a later query
  EXPECT_NEAR(p.At(1.5), 1.2, 1e-12);
  EXPECT_NEAR(p.At(1.0), 1.2, 1e-12);
}

TEST(SpeedProfileTest, TooFastASpeedChangeNamesTheSegment) {
  ExpectInvalid([] { return SpeedProfile({{0, 1}, {1, 1.2}, {1.5, 2.2}}, 0.5, "run.json"); },
                {"run.json", "segment 2", "1 → 1.5 s", "1.2 → 2.2 m/s", "|dv/dt| = 2", "ρ = 0.5"});
  // With a larger bound it is fine.
  EXPECT_NO_THROW(SpeedProfile({{0, 1}, {1, 1.2}, {1.5, 2.2}}, 2.5));
  ExpectInvalid([] { return SpeedProfile::Coasting(3.0, 0.0, 1.0); }, {"segment 1", "exceeds"});
}

TEST(SpeedProfileTest, BadPoints) {
  ExpectInvalid([] { return SpeedProfile({}); }, {"no points"});
  ExpectInvalid([] { return SpeedProfile({{0.5, 1}}); }, {"point 1", "t = 0"});
  ExpectInvalid([] { return SpeedProfile({{0, 1}, {0, 1}}); }, {"point 2", "strictly increasing"});
  ExpectInvalid([] { return SpeedProfile({{0, -1}}); }, {"point 1", "≥ 0"});
  ExpectInvalid([] { return SpeedProfile({{0, 1}}, 0.0); }, {"ρ"});
}

TEST(SpeedProfileTest, CsvText) {
  const SpeedProfile p = SpeedProfile::FromCsvText("# coasting\nt,v\n0,2.1\n\n10.5, 1.6\n", "p.csv");
  ASSERT_EQ(p.points().size(), 2u);
  EXPECT_DOUBLE_EQ(p.At(10.5), 1.6);
  ExpectInvalid([] { return SpeedProfile::FromCsvText("t,v\n0,1\n1;2\n", "p.csv"); },
                {"p.csv", "line 3", "\"1;2\"", "two numbers"});
  ExpectInvalid([] { return SpeedProfile::FromCsvText("0,1\n1,abc\n", "p.csv"); }, {"line 2"});
  ExpectInvalid([] { return SpeedProfile::FromCsvText("0,1,2\n", "p.csv"); }, {"line 1"});
  ExpectInvalid([] { return SpeedProfile::FromCsvText("# nothing\n", "p.csv"); }, {"no \"t,v\""});
  ExpectInvalid([] { return SpeedProfile::FromCsvText("0,1\n1,3\n", "p.csv"); }, {"p.csv", "segment 1"});
  EXPECT_THROW(SpeedProfile::FromCsvFile("/nonexistent/p.csv"), std::runtime_error);
}

}  // namespace
}  // namespace riderless::plant
