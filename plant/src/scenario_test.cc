#include "riderless/plant/scenario.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace riderless::plant {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
const std::string kData = RIDERLESS_PLANT_TESTDATA;

nlohmann::json Minimal() {
  return {{"duration_s", 5.0}, {"speed", {{"type", "constant"}, {"v", 2.0}}}};
}

void ExpectError(const nlohmann::json& doc, std::initializer_list<const char*> fragments) {
  try {
    ParseScenario(doc.dump(), "my_run.json");
    FAIL() << "expected an error for " << doc.dump();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("my_run.json"), std::string::npos) << what;
    for (const char* f : fragments) EXPECT_NE(what.find(f), std::string::npos) << what;
  }
}

TEST(ScenarioTest, NamedScenariosAreThePapersRuns) {
  EXPECT_EQ(NamedScenarioNames().size(), 3u);
  const Scenario u = NamedScenario("paper-uncontrolled");
  EXPECT_FALSE(u.controlled);
  EXPECT_DOUBLE_EQ(u.speed.At(0), 3.0);
  const Scenario c = NamedScenario("paper-controlled");
  EXPECT_TRUE(c.controlled);
  EXPECT_NEAR(c.x0(0), -2.25 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(c.speed.At(0), 1.7);
  EXPECT_DOUBLE_EQ(c.speed.At(10.5), 1.0);
  EXPECT_DOUBLE_EQ(c.duration, 10.5);
  const Scenario s = NamedScenario("paper-slap");
  ASSERT_EQ(s.disturbances.size(), 1u);
  EXPECT_DOUBLE_EQ(s.disturbances[0].torque, -26.0);
  EXPECT_DOUBLE_EQ(s.speed.At(10.5), 1.6);
  try {
    NamedScenario("paper-slapp");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("paper-slap"), std::string::npos);
  }
}

TEST(ScenarioTest, ExampleFileParses) {
  const Scenario s = LoadScenario(kData + "/slap-gust.json");
  EXPECT_EQ(s.name, "slap-and-gust");
  EXPECT_EQ(s.model.value(), "paper");
  EXPECT_DOUBLE_EQ(s.duration, 8.0);
  EXPECT_NEAR(s.x0(0), 0.5 * kDeg, 1e-15);
  EXPECT_NEAR(s.fall_angle, 30 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(s.speed.At(10.5), 1.6);  // from the CSV beside it
  ASSERT_EQ(s.disturbances.size(), 2u);
  EXPECT_DOUBLE_EQ(s.disturbances[1].t_start, 4.0);
  EXPECT_DOUBLE_EQ(s.torque_limit.value(), 1.5);
  EXPECT_EQ(LoadScenario("paper-slap").name, "paper-slap");
}

TEST(ScenarioTest, SpeedProfileKinds) {
  nlohmann::json d = Minimal();
  d["speed"] = {{"type", "coasting"}, {"v0", 1.7}, {"v1", 1.0}, {"duration_s", 10.5}};
  EXPECT_DOUBLE_EQ(ParseScenario(d.dump(), "x").speed.At(10.5), 1.0);
  d["speed"] = {{"type", "points"}, {"points", {{0, 1.0}, {2, 1.5}, {4, 1.5}}}};
  EXPECT_DOUBLE_EQ(ParseScenario(d.dump(), "x").speed.At(1.0), 1.25);
  d["initial_state"] = {{"phi_rad", 0.01}, {"delta_dot_deg_s", 10}};
  const Scenario s = ParseScenario(d.dump(), "x");
  EXPECT_DOUBLE_EQ(s.x0(0), 0.01);
  EXPECT_NEAR(s.x0(3), 10 * kDeg, 1e-15);
  EXPECT_EQ(s.name, "x");
}

TEST(ScenarioTest, BadFilesNameTheKeyAndExpectation) {
  ExpectError(nlohmann::json::array(), {"array", "expected an object"});
  nlohmann::json d = Minimal();
  d.erase("duration_s");
  ExpectError(d, {"'duration_s'", "missing"});
  d = Minimal();
  d["duration_s"] = "ten";
  ExpectError(d, {"'duration_s'", "string", "expected"});
  d = Minimal();
  d["durations"] = 3;
  ExpectError(d, {"unknown key 'durations'"});
  d = Minimal();
  d["speed"] = {{"type", "rocket"}};
  ExpectError(d, {"'speed.type'", "\"rocket\"", "coasting"});
  d = Minimal();
  d["speed"] = {{"type", "points"}, {"points", {{0, 1.0}, {1, 3.0}}}};
  ExpectError(d, {"'speed'", "segment 1", "exceeds", "ρ = 0.5"});
  d = Minimal();
  d["speed"] = {{"type", "points"}, {"points", {{0, 1.0}, {1}}}};
  ExpectError(d, {"'speed.points[1]'", "[t_s, v_m_s]"});
  d = Minimal();
  d["disturbances"] = {{{"t_s", 1}, {"duration_s", 0.1}, {"roll_torque_Nm", 5}},
                       {{"t_s", 2}, {"duration_s", -0.1}, {"roll_torque_Nm", 5}}};
  ExpectError(d, {"'disturbances[1].duration_s'", "positive"});
  d = Minimal();
  d["disturbances"] = {{{"t_s", 1}, {"roll_torque_Nm", 5}}};
  ExpectError(d, {"'disturbances[0].duration_s'", "missing"});
  d = Minimal();
  d["initial_state"] = {{"phi_rad", 0.01}, {"phi_deg", 1}};
  ExpectError(d, {"'initial_state.phi_rad'", "together with"});
  d = Minimal();
  d["fall_angle_deg"] = 120;
  ExpectError(d, {"'fall_angle_deg'", "(0, 90]"});
  d = Minimal();
  d["controlled"] = 1;
  ExpectError(d, {"'controlled'", "true or false"});
  try {
    ParseScenario("{\"duration_s\": 5,\n \"speed\": }", "my_run.json");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

TEST(ScenarioTest, MissingFilesAreNamed) {
  try {
    LoadScenario("/nonexistent/run.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/run.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("paper-controlled"), std::string::npos);
  }
  nlohmann::json d = Minimal();
  d["speed"] = {{"type", "file"}, {"path", "no-such.csv"}};
  try {
    ParseScenario(d.dump(), "/tmp/run.json", "/tmp");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp/no-such.csv"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace riderless::plant
