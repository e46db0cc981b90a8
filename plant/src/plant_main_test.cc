// The riderless-plant executable, end to end (no DDS): model inspection and offline runs.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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
