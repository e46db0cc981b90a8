// The riderless-plant executable, end to end (no DDS): model inspection and offline runs.

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "riderless/plant/recorder.h"

namespace {

struct Result {
  int status;
  std::string out;
};

Result RunExe(const std::string& args) {
  const std::string cmd = std::string(RIDERLESS_PLANT_EXE) + " " + args + " 2>/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

TEST(PlantMainTest, EigenvaluesJson) {
  const Result r = RunExe("--model paper --eigenvalues --speeds 0:10:0.5 --json");
  ASSERT_EQ(r.status, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["model"], "paper");
  EXPECT_EQ(j["speeds"].size(), 21u);
  EXPECT_NEAR(j["weave_speed"].get<double>(), 3.3166, 1e-3);
  const Result b = RunExe("--model benchmark --eigenvalues --speeds 0:10:1 --json");
  ASSERT_EQ(b.status, 0);
  EXPECT_NEAR(nlohmann::json::parse(b.out)["capsize_speed"].get<double>(), 6.02426201538837, 1e-9);
}

TEST(PlantMainTest, OfflineControlledRunWithRecord) {
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("riderless-main-" + std::to_string(::getpid()) + ".csv")).string();
  const Result r = RunExe("--scenario paper-controlled --gains-vector 30.832,-2.201,7.938,-0.772 "
                       "--json --record " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fallen"], false);
  EXPECT_NEAR(j["t_end"].get<double>(), 10.5, 1e-9);
  EXPECT_EQ(j["missing_commands"], 0);
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 1050);
  std::filesystem::remove(csv);
}

// --record-estimate with --sensors: the estimator's state beside the true one, a bias that is
// there and found; without --sensors the state given is the true one and no bias is known.
TEST(PlantMainTest, RecordEstimateHasTheSensorChainsEstimateBesideTheTruth) {
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("riderless-estimate-" + std::to_string(::getpid()) + ".csv")).string();
  const Result r = RunExe("--scenario paper-controlled --gains-vector 30.832,-2.201,7.938,-0.772 "
                          "--duration 5 --json --sensors --record-estimate --record " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  const riderless::plant::Record rec = riderless::plant::ReadRecordFile(csv);
  ASSERT_TRUE(rec.estimate);
  ASSERT_EQ(rec.rows.size(), 500u);
  double worst = 0, differs = 0;
  for (const auto& row : rec.rows) {
    worst = std::max(worst, std::abs(row.phi_hat - row.phi));
    differs = std::max(differs, std::abs(row.v_hat - row.v));
    ASSERT_TRUE(std::isfinite(row.gyro_bias) && std::isfinite(row.gyro_bias_hat)) << row.t;
  }
  EXPECT_GT(worst, 0.0) << "the sensors measure, they do not copy";
  EXPECT_LT(worst, 0.5 * M_PI / 180) << "the estimate follows the roll";
  EXPECT_GT(differs, 0.0) << "the encoder's speed is quantized";
  // The chain's bias starts at 0.05 °/s (SensorConfig) and the estimator finds it at standstill.
  EXPECT_NEAR(rec.rows.front().gyro_bias, 0.05 * M_PI / 180, 0.01 * M_PI / 180);
  EXPECT_NEAR(rec.rows.back().gyro_bias_hat, rec.rows.back().gyro_bias, 0.05 * M_PI / 180);
  const Result plain = RunExe("--scenario paper-controlled --gains-vector 30.832,-2.201,7.938,-0.772 "
                              "--duration 0.1 --json --record-estimate --record " + csv);
  ASSERT_EQ(plain.status, 0) << plain.out;
  const riderless::plant::Record exact = riderless::plant::ReadRecordFile(csv);
  ASSERT_FALSE(exact.rows.empty());
  for (const auto& row : exact.rows) {
    EXPECT_EQ(row.phi_hat, row.phi);
    EXPECT_EQ(row.delta_dot_hat, row.delta_dot);
    EXPECT_TRUE(std::isnan(row.gyro_bias) && std::isnan(row.gyro_bias_hat));
  }
  std::filesystem::remove(csv);
  EXPECT_EQ(RunExe("--scenario paper-controlled --record-estimate").status, 2);
}

TEST(PlantMainTest, RecordLegsAddsTheLatencyColumnsAndNeedsARecord) {
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("riderless-legs-" + std::to_string(::getpid()) + ".csv")).string();
  const Result r = RunExe("--scenario paper-controlled --gains-vector 30.832,-2.201,7.938,-0.772 "
                          "--duration 0.1 --json --record-legs --record " + csv);
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us,"
                  "state_out_us,to_controller_us,compute_us,to_plant_us,period_start_ns,command");
  std::getline(in, line);
  EXPECT_TRUE(line.ends_with(",nan,nan,nan,nan,0,fresh")) << line;  // offline: no bus, no legs
  std::filesystem::remove(csv);
  EXPECT_EQ(RunExe("--scenario paper-controlled --record-legs").status, 2);
}

TEST(PlantMainTest, UncontrolledFalls) {
  const Result r = RunExe("--scenario paper-uncontrolled --json");
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(nlohmann::json::parse(r.out)["fallen"], true);
}

TEST(PlantMainTest, BadInputIsAnErrorExit) {
  EXPECT_EQ(RunExe("--scenario paper-controlled --gains-vector 1,2,3").status, 1);
  EXPECT_EQ(RunExe("--scenario paper-controlled").status, 1);  // controlled needs gains
  EXPECT_EQ(RunExe("--eigenvalues --speeds 0:10").status, 1);
  EXPECT_EQ(RunExe("--eigenvalues --model /nonexistent.json").status, 1);
  EXPECT_EQ(RunExe("").status, 2);
}

}  // namespace
