// Hostile documents: the shapes issue 10 found crashing the controller and riderless-gains
// (deep nesting), and every other limit of the parser. Each is refused with a message that
// names the source, the limit and what was expected; none crashes or recurses.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "riderless/gains/gain_schedule.h"
#include "test_schedules.h"

namespace riderless::gains {
namespace {

using Json = nlohmann::ordered_json;

std::string Refusal(std::string_view text) {
  try {
    ParseGainSchedule(text, "push 7");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 200);
  return {};
}

void ExpectLimit(const std::string& why, const std::string& limit) {
  EXPECT_EQ(why.rfind("push 7: ", 0), 0u) << why;
  EXPECT_NE(why.find("(" + limit + ")"), std::string::npos) << why;
  EXPECT_NE(why.find("expected a gain schedule (riderless.gain-schedule/1) of at most 1048576 bytes"),
            std::string::npos)
      << why;
  // The acknowledgement carries 512 characters of it: the limit must be within them.
  EXPECT_LT(why.find("(" + limit + ")"), 400u) << why;
}

Json Valid() { return Json::parse(SerializeGainSchedule(testing::SmallSchedule())); }

// Issue 10's crash: nlohmann parses this without recursion, but printing it for the error
// message recursed a million levels deep (SIGSEGV in the controller's loader thread).
TEST(GainScheduleLimits, RefusesDeepNestingAnywhere) {
  const std::string deep = std::string(500'000, '[') + std::string(500'000, ']');
  ExpectLimit(Refusal(deep), "nesting depth");
  const std::string in_a_key =
      R"({"format": )" + std::string(100'000, '[') + std::string(100'000, ']') + "}";
  const std::string why = Refusal(in_a_key);
  ExpectLimit(why, "nesting depth");
  EXPECT_NE(why.find("format[0][0]"), std::string::npos) << why;
  const std::string objects = [] {
    std::string s;
    for (int i = 0; i < 100'000; ++i) s += R"({"a":)";
    s += "1";
    for (int i = 0; i < 100'000; ++i) s += "}";
    return s;
  }();
  ExpectLimit(Refusal(objects), "nesting depth");
}

TEST(GainScheduleLimits, RefusesAnOversizedDocumentBeforeParsing) {
  // Not even valid JSON: the size is refused first, whatever the bytes are.
  ExpectLimit(Refusal(std::string(kMaxGainScheduleBytes + 1, '[')), "document size");
}

TEST(GainScheduleLimits, RefusesTooManySpeeds) {
  Json j = Valid();
  j["speeds"] = Json::array();
  for (std::size_t i = 0; i <= kMaxGainScheduleSpeeds; ++i) j["speeds"].push_back(0.001 * i);
  const std::string why = Refusal(j.dump());
  ExpectLimit(why, "array length");
  EXPECT_NE(why.find("speeds[1024]"), std::string::npos) << why;
}

TEST(GainScheduleLimits, RefusesLongStringsAndManyKeys) {
  Json j = Valid();
  j["label"] = std::string(5000, 'x');
  ExpectLimit(Refusal(j.dump()), "string length");
  Json k = Valid();
  for (int i = 0; i < 100; ++i) k["design"]["extra" + std::to_string(i)] = i;
  ExpectLimit(Refusal(k.dump()), "object members");
}

TEST(GainScheduleLimits, RefusesAbsurdNumbers) {
  Json j = Valid();
  j["Y"][0][0][0] = 1e300;
  EXPECT_NE(Refusal(j.dump()).find("magnitude at most 1e12"), std::string::npos);
  Json k = Valid();
  k["design"]["grid_intervals"] = 18446744073709551615ull;
  EXPECT_NE(Refusal(k.dump()).find("key 'design.grid_intervals'"), std::string::npos);
  Json m = Valid();
  m["design"]["iterations"] = -9223372036854775807ll;
  EXPECT_NE(Refusal(m.dump()).find("an integer of magnitude at most 1e9"), std::string::npos);
}

TEST(GainScheduleLimits, WrongTypesAreDescribedBriefly) {
  // A huge array where a string belongs: the message says what it is, not all of it.
  Json j = Valid();
  j["format"] = Json::array();
  for (int i = 0; i < 1000; ++i) j["format"].push_back(i);
  const std::string why = Refusal(j.dump());
  EXPECT_NE(why.find("found an array of 1000 elements"), std::string::npos) << why;
  EXPECT_LT(why.size(), 300u) << why;
}

TEST(GainScheduleLimits, AcceptsAScheduleAtTheSpeedLimit) {
  GainSchedule s = testing::SmallSchedule();
  while (s.speeds.size() < kMaxGainScheduleSpeeds) {
    s.speeds.push_back(s.speeds.back() + 1e-3);
    s.K.push_back(s.K.back());
    s.Y.push_back(s.Y.back());
    s.Kbar.push_back(s.Kbar.back());
  }
  const std::string text = SerializeGainSchedule(s);
  EXPECT_LT(text.size(), kMaxGainScheduleBytes);
  EXPECT_EQ(ParseGainSchedule(text, "big").speeds.size(), kMaxGainScheduleSpeeds);
}

}  // namespace
}  // namespace riderless::gains
