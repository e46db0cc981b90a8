// Swapping gain schedules while the bicycle balances in real time: many pushes over the bus
// and replacements of the watched file, a bad one of each among them. No period may be
// missed, the bad ones are rejected with their reason while the running schedule stays,
// and every acknowledgement says which schedule is active.
//
// "Missed" is a late or missing command, or a period the plant skipped after an overrun. It
// is judged against the machine: a shared VM sometimes does not run a CPU for 10–50 ms
// (riderless/process/stall_witness.h), and a period in which one CPU stood still for at least
// half the period is the machine's, not the controller's. Such periods are reported, bounded
// (at most kMaxStalledPeriods), and excused; any other missed period fails the test.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "riderless/bus/bus.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/process/stall_witness.h"
#include "run_helpers.h"
#include "test_domains.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
using process::ExplainMisses;
using process::MissedPeriod;
using process::MissVerdict;
using process::Stall;
using process::StallWitness;

constexpr std::int64_t kPeriodNs = 10'000'000;
// More stalled periods than this (2 % of a 10 s run) and the machine is too busy to judge
// by. One stall usually costs two: the period it hit, and the one skipped after its overrun.
constexpr std::size_t kMaxStalledPeriods = 20;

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

// The acknowledgement of a file load (request_id 0) about `schedule_id` ("" for a file that
// did not parse), waiting up to 20 s; earlier file acknowledgements (the start load, kept
// by the transient-local topic) are passed over.
std::optional<bus::GainScheduleAck> FileAck(bus::Reader<bus::GainScheduleAck>& acks,
                                            const std::string& schedule_id) {
  const auto end = std::chrono::steady_clock::now() + 20s;
  bus::GainScheduleAck ack;
  while (std::chrono::steady_clock::now() < end) {
    if (!acks.Wait(50ms)) continue;
    while (acks.Take(ack)) {
      if (ack.request_id == 0 && ack.schedule_id == schedule_id) return ack;
    }
  }
  return std::nullopt;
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

  // The test listens to the acknowledgements itself, from before the controller starts.
  bus::BusOptions bus_options;
  bus_options.domain_id = kDomainLiveSwap;
  auto participant = bus::CreateParticipant(bus_options);
  auto acks = participant->CreateReader<bus::GainScheduleAck>();
  const std::string record = dir + "/run.csv";
  StallWitness witness;
  Process controller({BinDir() + "/riderless-controller", "--domain", domain, "--gains", watched,
                      "--json", "--rt"});
  Process plant({BinDir() + "/riderless-plant", "--scenario", "paper-controlled", "--mode",
                 "realtime", "--domain", domain, "--duration", "10", "--json", "--rt",
                 "--record", record, "--record-legs"});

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
      // The watched file replaced: twice good, once bad. Each time, wait for the file's
      // acknowledgement (request_id 0): replacements faster than the loader checks them
      // coalesce into the newest, by design, which would hide the bad one.
      ReplaceAtomically(watched, text_b);
      auto fa = FileAck(*acks, b.schedule_id);
      ASSERT_TRUE(fa.has_value());
      EXPECT_TRUE(fa->accepted) << fa->reason.str();
      EXPECT_EQ(fa->active_schedule_id, b.schedule_id);
      ReplaceAtomically(watched, text_a.substr(0, 1000));
      fa = FileAck(*acks, "");
      ASSERT_TRUE(fa.has_value());
      EXPECT_FALSE(fa->accepted);
      EXPECT_NE(fa->reason.str().find("active.json"), std::string::npos) << fa->reason.str();
      EXPECT_EQ(fa->active_schedule_id, b.schedule_id);  // the running one stays
      ReplaceAtomically(watched, text_a);
      fa = FileAck(*acks, a.schedule_id);
      ASSERT_TRUE(fa.has_value());
      EXPECT_TRUE(fa->accepted);
      EXPECT_EQ(fa->active_schedule_id, a.schedule_id);
    }
  }
  ASSERT_TRUE(plant.Running()) << "the run ended before the swaps did: " << plant.Describe();
  ASSERT_EQ(plant.Wait(30s), 0) << plant.Describe();
  controller.Stop(SIGINT, 5s);

  const std::vector<Stall> stalls = witness.Stop();

  const auto p = nlohmann::json::parse(plant.StdoutLines().back());
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);

  // Every period the plant missed (the record's own reading of it), with where its latency
  // went; the record and the plant's counts agree.
  const plant::Record rec = plant::ReadRecordFile(record);
  std::vector<MissedPeriod> misses;
  std::size_t counted = 0, gaps = 0;
  for (const plant::RecordedMiss& m : plant::MissedPeriods(rec, kPeriodNs)) {
    const RecordRow& r = rec.rows[m.row];
    char what[256];
    if (m.skipped) {
      ++gaps;
      std::snprintf(what, sizeof what, "t = %.2f s overran: %lld period(s) skipped", r.t,
                    static_cast<long long>(m.periods_skipped));
    } else {
      ++counted;
      std::snprintf(what, sizeof what,
                    "t = %.2f s: %s, latency %.0f µs (state out %.0f, to controller %.0f, "
                    "compute %.0f, to plant %.0f)",
                    r.t, r.command == plant::CommandSample::Status::kLate ? "late" : "missing",
                    r.latency_us, r.state_out_us, r.to_controller_us, r.compute_us,
                    r.to_plant_us);
    }
    misses.push_back({m.start_ns, what});
  }
  EXPECT_EQ(counted, p["missing_commands"].get<std::size_t>() +
                         p["late_commands"].get<std::size_t>())
      << p.dump(2);
  // Every overrun is a gap, but for one of the last period: the time it skipped lies after
  // the run (no row follows it), and is no period of the run.
  const auto overruns = p["period_overruns"].get<std::size_t>();
  EXPECT_TRUE(gaps == overruns || gaps + 1 == overruns)
      << gaps << " gaps, " << overruns << " overruns\n" << p.dump(2);
  const MissVerdict verdict = ExplainMisses(misses, stalls, kPeriodNs);
  std::int64_t longest = 0;
  for (const Stall& s : stalls) longest = std::max(longest, s.length_ns());
  std::printf("stall witness (%s, %d CPUs): %zu stalls over 0.5 ms, longest %.1f ms; "
              "periods missed %zu, of them in a stall %zu\n",
              witness.realtime() ? "SCHED_FIFO" : "not real-time", witness.cpus(), stalls.size(),
              static_cast<double>(longest) / 1e6, misses.size(), verdict.explained.size());
  for (const auto& m : verdict.explained) std::printf("  machine stalled: %s\n", m.what.c_str());
  for (const auto& m : verdict.unexplained) ADD_FAILURE() << "missed, machine running: " << m.what;
  EXPECT_LE(verdict.explained.size(), kMaxStalledPeriods)
      << "the machine stalled in too many periods to judge the controller by";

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
