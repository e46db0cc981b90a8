// Swapping gain schedules while the bicycle balances in real time: many pushes over the bus
// and replacements of the watched file, a bad one of each among them. No period may be
// missed, the bad ones are rejected with their reason while the running schedule stays,
// and every acknowledgement says which schedule is active.

#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "riderless/gains/gain_schedule.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;

// Replaces `path` the way an operator should: write beside it, rename over it.
void ReplaceAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << contents;
  }
  std::filesystem::rename(tmp, path);
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

nlohmann::json Push(const std::string& file, const std::string& domain, bool force, int* rc) {
  std::vector<std::string> argv = {BinDir() + "/riderless-gains", "push", file, "--domain",
                                   domain, "--json", "--timeout", "20"};
  if (force) argv.push_back("--force");
  Process p(argv);
  *rc = p.Wait(30s);
  const auto lines = p.StdoutLines();
  return lines.empty() ? nlohmann::json(nullptr) : nlohmann::json::parse(lines.back());
}

TEST(LiveSwap, ManySwapsWhileBalancingMissNoPeriod) {
  const std::string domain = std::to_string(kDomainLiveSwap);
  const std::string dir = TempFile("swap", "");
  std::filesystem::create_directories(dir);
  const std::string shipped = SourceDir() + "/gains/schedules/paper-prototype.json";
  // Two good schedules with different ids (same gains, another label) and a bad one.
  gains::GainSchedule a = gains::ParseGainScheduleFile(shipped);
  gains::GainSchedule b = a;
  b.label = "swap-b";
  b.schedule_id = gains::ComputeScheduleId(b);
  ASSERT_NE(a.schedule_id, b.schedule_id);
  const std::string file_a = dir + "/a.json", file_b = dir + "/b.json", bad = dir + "/bad.json";
  gains::WriteGainScheduleFile(a, file_a);
  gains::WriteGainScheduleFile(b, file_b);
  const std::string text_a = Slurp(file_a), text_b = Slurp(file_b);
  {
    std::ofstream out(bad);
    out << text_a.substr(0, text_a.size() / 2);  // truncated
  }
  const std::string watched = dir + "/active.json";
  ReplaceAtomically(watched, text_a);

  Process controller({BinDir() + "/riderless-controller", "--domain", domain, "--gains", watched,
                      "--json", "--rt"});
  Process plant({BinDir() + "/riderless-plant", "--scenario", "paper-controlled", "--mode",
                 "realtime", "--domain", domain, "--duration", "10", "--json", "--rt"});

  std::string expect_active = a.schedule_id;
  int rc = 0;
  for (int i = 0; i < 10; ++i) {
    const bool use_b = i % 2 == 0;
    const auto ack = Push(use_b ? file_b : file_a, domain, false, &rc);
    ASSERT_EQ(rc, 0) << "push " << i << ": " << ack.dump();
    expect_active = use_b ? b.schedule_id : a.schedule_id;
    EXPECT_TRUE(ack["accepted"].get<bool>());
    EXPECT_EQ(ack["active_schedule_id"], expect_active);
    if (i == 4) {
      // A bad push among them: rejected with its reason; the running one stays.
      const auto nack = Push(bad, domain, true, &rc);
      EXPECT_EQ(rc, 1) << nack.dump();
      EXPECT_FALSE(nack["accepted"].get<bool>());
      EXPECT_NE(nack["reason"].get<std::string>().find("truncated"), std::string::npos)
          << nack.dump();
      EXPECT_EQ(nack["active_schedule_id"], expect_active);
    }
    if (i == 6) {
      // The watched file replaced: twice good, once bad.
      ReplaceAtomically(watched, text_b);
      std::this_thread::sleep_for(300ms);
      ReplaceAtomically(watched, text_a.substr(0, 1000));
      std::this_thread::sleep_for(300ms);
      ReplaceAtomically(watched, text_a);
      std::this_thread::sleep_for(300ms);
    }
  }
  ASSERT_TRUE(plant.Running()) << "the run ended before the swaps did: " << plant.Describe();
  ASSERT_EQ(plant.Wait(30s), 0) << plant.Describe();
  controller.Stop(SIGINT, 5s);

  const auto p = nlohmann::json::parse(plant.StdoutLines().back());
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_EQ(p["missing_commands"], 0) << p.dump(2);
  EXPECT_EQ(p["late_commands"], 0) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);

  const auto c = nlohmann::json::parse(controller.StdoutLines().back());
  // 1 at start + 10 pushes + 2 good file replacements; 1 bad push + 1 bad file.
  EXPECT_EQ(c["schedules_accepted"], 13) << c.dump(2);
  EXPECT_EQ(c["schedules_rejected"], 2) << c.dump(2);
  EXPECT_EQ(c["active_schedule_id"], a.schedule_id);
  // The loop took each accepted schedule between two periods.
  EXPECT_GE(c["swaps_applied"].get<int>(), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace riderless::testing
