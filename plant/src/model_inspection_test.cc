#include "riderless/plant/model_inspection.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

namespace riderless::plant {
namespace {

TEST(ModelInspectionTest, SpeedRange) {
  const SpeedRange r = ParseSpeedRange("0:10:0.5");
  EXPECT_EQ(r.count(), 21u);
  EXPECT_DOUBLE_EQ(r.at(20), 10.0);
  EXPECT_EQ(ParseSpeedRange("1:1:0.1").count(), 1u);
  EXPECT_EQ(ParseSpeedRange("0:1:0.3").count(), 4u);  // 0, 0.3, 0.6, 0.9
  for (const char* bad : {"0:10", "0:10:0", "a:10:1", "5:1:1", "-1:1:1", "0:10:0.5:1", "0:10:",
                          "0:1e9:1e-9", "0:inf:1"}) {
    try {
      ParseSpeedRange(bad);
      FAIL() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("start:stop:step"), std::string::npos);
    }
  }
}

TEST(ModelInspectionTest, ReportShape) {
  const nlohmann::json j = EigenvalueReport(model::PaperPrototype(), ParseSpeedRange("0:10:0.5"));
  EXPECT_EQ(j["model"], "paper");
  EXPECT_NEAR(j["weave_speed"].get<double>(), 3.3166, 1e-3);
  EXPECT_NEAR(j["capsize_speed"].get<double>(), 4.0433, 1e-3);
  ASSERT_EQ(j["speeds"].size(), 21u);
  EXPECT_EQ(j["speeds"][0]["v"], 0.0);
  ASSERT_EQ(j["speeds"][0]["eigenvalues"].size(), 4u);
  EXPECT_NEAR(j["speeds"][0]["eigenvalues"][0][0].get<double>(), 3.743, 1e-3);
  EXPECT_EQ(j["speeds"][0]["eigenvalues"][0][1].get<double>(), 0.0);
}

TEST(ModelInspectionTest, PlotWritesAPng) {
  const std::string png = (std::filesystem::temp_directory_path() /
                           ("riderless-eig-" + std::to_string(::getpid()) + ".png")).string();
  const nlohmann::json j = EigenvalueReport(model::PaperPrototype(), ParseSpeedRange("0:10:0.1"));
  PlotEigenvalues(j, png);
  std::ifstream in(png, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(png), 10000u);
  std::filesystem::remove(png);
}

TEST(ModelInspectionTest, MissingGnuplotIsAClearError) {
  const std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);
  const nlohmann::json j = EigenvalueReport(model::PaperPrototype(), ParseSpeedRange("0:1:0.5"));
  try {
    PlotEigenvalues(j, "/tmp/x.png");
    ::setenv("PATH", saved.c_str(), 1);
    FAIL();
  } catch (const std::runtime_error& e) {
    ::setenv("PATH", saved.c_str(), 1);
    EXPECT_NE(std::string(e.what()).find("gnuplot not found"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gnuplot-nox"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace riderless::plant
