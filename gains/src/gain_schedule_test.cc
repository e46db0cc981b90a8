#include "riderless/gains/gain_schedule.h"

#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_schedules.h"

namespace riderless::gains {
namespace {

using Json = nlohmann::ordered_json;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parses `text` expecting rejection; returns the message.
std::string Rejection(const std::string& text) {
  try {
    ParseGainSchedule(text, "bad.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << text.substr(0, 200);
  return {};
}

// The message names the file, the key and what was expected.
void ExpectNames(const std::string& message, const std::string& key) {
  EXPECT_NE(message.find("bad.json"), std::string::npos) << message;
  EXPECT_NE(message.find("key '" + key + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("expected"), std::string::npos) << message;
}

class GainScheduleFileTest : public ::testing::Test {
 protected:
  GainSchedule schedule_ = testing::SmallSchedule();
  std::string text_ = SerializeGainSchedule(schedule_);
  Json json() const { return Json::parse(text_); }
};

TEST_F(GainScheduleFileTest, RoundTripIsExact) {
  const GainSchedule back = ParseGainSchedule(text_, "mem");
  EXPECT_EQ(back.schedule_id, schedule_.schedule_id);
  EXPECT_EQ(back.speeds, schedule_.speeds);
  ASSERT_EQ(back.K.size(), schedule_.K.size());
  for (size_t i = 0; i < back.K.size(); ++i) {
    EXPECT_EQ(back.K[i], schedule_.K[i]);
    EXPECT_EQ(back.Y[i], schedule_.Y[i]);
    EXPECT_EQ(back.Kbar[i], schedule_.Kbar[i]);
  }
  EXPECT_TRUE(back.model.SameAs(schedule_.model, 0.0));
  EXPECT_EQ(back.certified_range, schedule_.certified_range);
  EXPECT_EQ(back.design.disk_radius, schedule_.design.disk_radius);
  EXPECT_EQ(back.design.solver, schedule_.design.solver);
  EXPECT_EQ(ComputeScheduleId(back), back.schedule_id);
  EXPECT_EQ(SerializeGainSchedule(back), text_);
}

// Issue 29: the model box a design was made robust to is in the file, only when there is one.
TEST_F(GainScheduleFileTest, TheModelBoxRoundTripsAndIsWrittenOnlyForABox) {
  EXPECT_FALSE(json()["design"].contains("model_box"));
  GainSchedule boxed = schedule_;
  boxed.design.model_box = model::ParseModelBox("gravity=0.27,stiffness=0.15");
  const std::string text = SerializeGainSchedule(boxed);
  const GainSchedule back = ParseGainSchedule(text, "mem");
  EXPECT_EQ(back.design.model_box.half_width, boxed.design.model_box.half_width);
  EXPECT_EQ(SerializeGainSchedule(back), text);
  Json j = Json::parse(text);
  j["design"]["model_box"] = {{"mass", 0.1}};
  ExpectNames(Rejection(j.dump()), "design.model_box.mass");
  j["design"]["model_box"] = {{"gravity", 0.5}};
  ExpectNames(Rejection(j.dump()), "design.model_box.gravity");
  j["design"]["model_box"] = {{"gravity", "0.1"}};
  ExpectNames(Rejection(j.dump()), "design.model_box.gravity");
  j["design"]["model_box"] = 0.1;
  ExpectNames(Rejection(j.dump()), "design.model_box");
}

// Issue 26: a design for a delay's held gains and its delay are in the file, only for one;
// every bad form is refused with its key.
TEST_F(GainScheduleFileTest, HeldGainsRoundTripAndAreRefusedWhenMalformed) {
  EXPECT_FALSE(json().contains("held_gains"));
  EXPECT_FALSE(json()["design"].contains("delay_ms"));
  GainSchedule held = schedule_;
  held.interpolation = Interpolation::kLinearK;
  held.held = {{0.1, 0.02}, {0.2, 0.03}, {0.3, -0.04}};
  held.design.delay_ms = 15;
  held.schedule_id = ComputeScheduleId(held);
  EXPECT_NE(held.schedule_id, schedule_.schedule_id);
  const std::string text = SerializeGainSchedule(held);
  const GainSchedule back = ParseGainSchedule(text, "mem");
  EXPECT_EQ(back.held, held.held);
  EXPECT_EQ(back.design.delay_ms, 15.0);
  EXPECT_EQ(SerializeGainSchedule(back), text);
  const Json good = Json::parse(text);
  Json j = good;
  j["held_gains"].erase(2);
  ExpectNames(Rejection(j.dump()), "held_gains");
  j = good;
  j["held_gains"][1] = Json::array();
  ExpectNames(Rejection(j.dump()), "held_gains[1]");
  j = good;
  j["held_gains"][1].push_back(0.0);  // one row longer than the others
  ExpectNames(Rejection(j.dump()), "held_gains[1]");
  j = good;
  j["held_gains"][0] = std::vector<double>(kMaxHeldInputs + 1, 0.0);
  ExpectNames(Rejection(j.dump()), "held_gains[0]");
  j = good;
  j["held_gains"][2][1] = "NaN";
  ExpectNames(Rejection(j.dump()), "held_gains[2][1]");
  j = good;
  j["held_gains"][2] = 0.5;
  ExpectNames(Rejection(j.dump()), "held_gains[2]");
  j = good;
  j["design"]["delay_ms"] = -1;
  ExpectNames(Rejection(j.dump()), "design.delay_ms");
  // What the held gains are certified for is part of them: without it, or with a delay their
  // number does not fit (2 gains are ⌊15 / 10⌋ + 1), or a delay with no held gains, refused.
  j = good;
  j["design"].erase("delay_ms");
  ExpectNames(Rejection(j.dump()), "design.delay_ms");
  j = good;
  j["design"]["delay_ms"] = 35;
  ExpectNames(Rejection(j.dump()), "held_gains[0]");
  j = good;
  j.erase("held_gains");
  ExpectNames(Rejection(j.dump()), "design.delay_ms");
  GainSchedule other = held;
  other.design.delay_ms = 19;
  EXPECT_NE(ComputeScheduleId(other), held.schedule_id);
  // Linear in v between grid points is the design's own interpolation; "paper" has no held form.
  j = Json::parse(SerializeGainSchedule(schedule_));
  j["held_gains"] = good["held_gains"];
  ExpectNames(Rejection(j.dump()), "interpolation");
}

TEST_F(GainScheduleFileTest, RejectsNotJson) {
  const std::string m = Rejection("this is not json");
  EXPECT_NE(m.find("not valid JSON"), std::string::npos) << m;
  EXPECT_NE(m.find("bad.json"), std::string::npos) << m;
}

TEST_F(GainScheduleFileTest, RejectsTruncated) {
  const std::string m = Rejection(text_.substr(0, text_.size() / 2));
  EXPECT_NE(m.find("truncated"), std::string::npos) << m;
  EXPECT_NE(m.find("key '"), std::string::npos) << m;  // where it stopped
}

TEST_F(GainScheduleFileTest, RejectsWrongFormatTag) {
  Json j = json();
  j["format"] = "riderless.gain-schedule/2";
  ExpectNames(Rejection(j.dump()), "format");
}

TEST_F(GainScheduleFileTest, RejectsMissingKey) {
  Json j = json();
  j.erase("Kbar");
  ExpectNames(Rejection(j.dump()), "Kbar");
}

TEST_F(GainScheduleFileTest, RejectsNaNString) {
  Json j = json();
  j["K"][1][2] = "NaN";
  ExpectNames(Rejection(j.dump()), "K[1][2]");
  j = json();
  j["design"]["rho"] = "Infinity";
  ExpectNames(Rejection(j.dump()), "design.rho");
}

TEST_F(GainScheduleFileTest, RejectsOverflowingNumber) {
  Json j = json();
  j["design"]["rho"] = 0.123456789;
  std::string text = j.dump();
  text.replace(text.find("0.123456789"), 11, "1e999");
  ExpectNames(Rejection(text), "design.rho");

  j = json();
  j["Y"][2][1][3] = 987654.321;
  text = j.dump();
  text.replace(text.find("987654.321"), 10, "-1e999");
  ExpectNames(Rejection(text), "Y[2][1][3]");
}

TEST_F(GainScheduleFileTest, RejectsWrongLengths) {
  Json j = json();
  j["K"].erase(1);
  ExpectNames(Rejection(j.dump()), "K");
  j = json();
  j["K"][0].erase(3);
  ExpectNames(Rejection(j.dump()), "K[0]");
  j = json();
  j["Y"][1].erase(0);
  ExpectNames(Rejection(j.dump()), "Y[1]");
  j = json();
  j["certified_range"].push_back(3.0);
  ExpectNames(Rejection(j.dump()), "certified_range");
}

TEST_F(GainScheduleFileTest, RejectsNonIncreasingSpeeds) {
  Json j = json();
  j["speeds"][2] = j["speeds"][1];
  ExpectNames(Rejection(j.dump()), "speeds[2]");
}

TEST_F(GainScheduleFileTest, RejectsYNotSymmetricPositiveDefinite) {
  Json j = json();
  j["Y"][1][0][1] = j["Y"][1][0][1].get<double>() + 1.0;
  ExpectNames(Rejection(j.dump()), "Y[1]");
  j = json();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) j["Y"][1][r][c] = r == c ? (r == 2 ? -1.0 : 1.0) : 0.0;
  }
  const std::string m = Rejection(j.dump());
  ExpectNames(m, "Y[1]");
  EXPECT_NE(m.find("positive definite"), std::string::npos) << m;
}

TEST_F(GainScheduleFileTest, RejectsUnknownInterpolation) {
  Json j = json();
  j["interpolation"] = "cubic";
  ExpectNames(Rejection(j.dump()), "interpolation");
}

TEST_F(GainScheduleFileTest, RejectsKInconsistentWithKbarAndY) {
  Json j = json();
  j["K"][1][0] = j["K"][1][0].get<double>() + 1.0;
  ExpectNames(Rejection(j.dump()), "K[1]");
}

TEST_F(GainScheduleFileTest, RejectsCertifiedRangeOutsideGrid) {
  Json j = json();
  j["certified_range"][1] = 100.0;
  ExpectNames(Rejection(j.dump()), "certified_range");
}

TEST_F(GainScheduleFileTest, RejectsScheduleForAnotherModel) {
  const GainSchedule s = ParseGainSchedule(text_, "bad.json");
  EXPECT_NO_THROW(RequireSameModel(s, model::PaperPrototype(), "bad.json"));
  Matrix4 a0 = s.model.A0();
  a0(2, 0) += 0.01;
  const model::LpvModel other("paper", a0, s.model.A1(), s.model.A2(), s.model.B(), s.model.E());
  try {
    RequireSameModel(s, other, "bad.json");
    FAIL() << "accepted a schedule for another bicycle";
  } catch (const std::invalid_argument& e) {
    ExpectNames(e.what(), "model");
    EXPECT_NE(std::string(e.what()).find("A0(2,0)"), std::string::npos) << e.what();
  }
  const model::LpvModel renamed("benchmark", s.model.A0(), s.model.A1(), s.model.A2(),
                                s.model.B(), s.model.E());
  EXPECT_THROW(RequireSameModel(s, renamed, "bad.json"), std::invalid_argument);
}

class AtomicWriteTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("riderless-gains-test-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "schedule.json").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  int FilesInDir() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++n;
    return n;
  }
  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(AtomicWriteTest, WritesAndReadsBack) {
  const GainSchedule s = testing::SmallSchedule();
  WriteGainScheduleFile(s, path_);
  EXPECT_EQ(ParseGainScheduleFile(path_).schedule_id, s.schedule_id);
  EXPECT_EQ(FilesInDir(), 1);
}

TEST_F(AtomicWriteTest, FailedWriteLeavesTheOldFile) {
  const GainSchedule s = testing::SmallSchedule();
  WriteGainScheduleFile(s, path_);
  const std::string before = ReadFile(path_);

  // A real write failure half way: the file-size limit makes write() fail with EFBIG
  // (even for root), after part of the temporary file has been written.
  struct rlimit old_limit;
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old_limit;
  small.rlim_cur = 1000;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  GainSchedule other = s;
  other.label = "other";
  other.schedule_id = ComputeScheduleId(other);
  EXPECT_THROW(WriteGainScheduleFile(other, path_), std::runtime_error);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old_limit), 0);
  std::signal(SIGXFSZ, old_handler);

  EXPECT_EQ(ReadFile(path_), before);
  EXPECT_EQ(FilesInDir(), 1) << "a temporary file was left behind";

  // An invalid schedule is refused before anything is touched.
  GainSchedule invalid = s;
  invalid.speeds[1] = invalid.speeds[0];
  EXPECT_THROW(WriteGainScheduleFile(invalid, path_), std::invalid_argument);
  EXPECT_EQ(ReadFile(path_), before);
  EXPECT_EQ(FilesInDir(), 1);

  // A folder that does not exist: nothing is created.
  EXPECT_THROW(WriteGainScheduleFile(s, (dir_ / "missing" / "x.json").string()),
               std::runtime_error);
}

}  // namespace
}  // namespace riderless::gains
