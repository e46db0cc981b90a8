// Issue 29 behind the hardware gateway: the emulated board as a version-1 board (no
// accelerometer: the gateway answers it in version 1 and its estimator integrates the gyro
// less the standstill bias, as before), and as a version-2 board on a wheel whose radius
// is 10 % off. Real time, through `riderless run --hardware-emulator`.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

nlohmann::json RunBoard(int domain, const std::vector<std::string>& board_args) {
  std::vector<std::string> argv = {BinDir() + "/riderless", "run", "--scenario", "paper-controlled",
                                   "--hardware-emulator", "--domain", std::to_string(domain),
                                   "--rt", "--json"};
  for (const auto& a : board_args) argv.push_back("--board-arg=" + a);
  Process run(argv);
  EXPECT_EQ(run.Wait(90s), 0) << run.Describe();
  const auto lines = run.StdoutLines();
  if (lines.empty()) {
    ADD_FAILURE() << run.Describe();
    return nullptr;
  }
  return nlohmann::json::parse(lines.back());
}

TEST(SensorsBehindTheGateway, AVersionOneBoardIsAnsweredInVersionOne) {
  const auto j = RunBoard(kDomainSensorsBoardV1, {"--protocol", "1"});
  ASSERT_TRUE(j.is_object());
  const auto& board = j["board"];
  ASSERT_TRUE(board.is_object()) << j.dump(2);
  EXPECT_FALSE(board["fallen"].get<bool>()) << board.dump(2);
  EXPECT_EQ(board["protocol"], 1);
  EXPECT_EQ(board["rx_errors"], 0) << board.dump(2);  // no version-2 frame reached it
  EXPECT_GT(board["commands_applied"].get<int>(), 900) << board.dump(2);
  EXPECT_LT(std::abs(board["phi_final_deg"].get<double>()), 0.5) << board.dump(2);
  const auto& link = j["plant"]["link"];
  EXPECT_EQ(link["protocol_version"], 1) << link.dump(2);
  EXPECT_EQ(link["estimator"]["accel_used"], 0) << link.dump(2);
}

TEST(SensorsBehindTheGateway, AVersionTwoBoardOnAWheelTenPercentOffStaysUp) {
  const auto j = RunBoard(kDomainSensorsBoardSpeed, {"--speed-scale", "1.1"});
  ASSERT_TRUE(j.is_object());
  const auto& board = j["board"];
  ASSERT_TRUE(board.is_object()) << j.dump(2);
  EXPECT_FALSE(board["fallen"].get<bool>()) << board.dump(2);
  EXPECT_EQ(board["protocol"], 2);
  const auto& link = j["plant"]["link"];
  EXPECT_EQ(link["protocol_version"], 2) << link.dump(2);
  EXPECT_GT(link["estimator"]["accel_used"].get<int>(), 900) << link.dump(2);
  std::printf("version-2 board, speed read 10 %% high: phi final %.3f deg, accelerometer offset %.3f m/s^2\n",
              board["phi_final_deg"].get<double>(), link["estimator"]["accel_offset_m_s2"].get<double>());
  EXPECT_LT(std::abs(board["phi_final_deg"].get<double>()), 1.0) << board.dump(2);
}

}  // namespace
}  // namespace riderless::testing
