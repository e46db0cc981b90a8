// Hostile gain documents pushed at a controller that balances the bicycle in real time, by a
// participant of the test's own (the bus library, not riderless-gains, which refuses such
// files before sending): issue 10's pathological nesting, and every other limit of the
// parser, in several shapes and sizes. The controller stays up, acknowledges each refusal
// with the limit that refused it, keeps the schedule it had, misses no period beyond the
// machine's stalls (judged with the stall witness, as in live_swap_test.cc), and the bicycle
// stays upright. Once per vendor.

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process.h"
#include "riderless/bus/bus.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/process/stall_witness.h"
#include "run_helpers.h"
#include "test_domains.h"
#include "wait_until.h"

namespace riderless::testing {
namespace {

using namespace std::chrono_literals;
using process::ExplainMisses;
using process::MissedPeriod;
using process::MissVerdict;
using process::Stall;
using process::StallWitness;

constexpr std::int64_t kPeriodNs = 10'000'000;
constexpr std::size_t kMaxStalledPeriods = 20;

struct Hostile {
  std::string what;
  std::string document;
  std::string reason;  // what the acknowledgement's reason must contain
};

std::string Repeat(const std::string& s, std::size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (std::size_t i = 0; i < n; ++i) out += s;
  return out;
}

std::vector<Hostile> Documents(const std::string& valid) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(valid);
  std::vector<Hostile> out;
  out.push_back({"issue 10: 200 000 nested arrays",
                 std::string(200'000, '[') + std::string(200'000, ']'), "(nesting depth)"});
  out.push_back({"nested objects inside a valid key",
                 R"({"format": )" + Repeat(R"({"a": )", 50'000) + "1" +
                     std::string(50'000, '}') + "}",
                 "format.a.a.a.a.a.a.a: nesting depth 9 exceeds the limit of 8 (nesting depth)"});
  // Over the parser's limit, under the bus's (bus::kMaxGainDocumentBytes): refused with a
  // reason. A bigger one the bus drops on receipt (tests/gain_sample_cap_test.cc).
  out.push_back({"1 MiB + 64 KiB of spaces", std::string((1 << 20) + (64 << 10), ' '),
                 "(document size)"});
  {
    auto k = j;
    k["speeds"] = nlohmann::ordered_json::array();
    for (int i = 0; i < 5000; ++i) k["speeds"].push_back(i * 1e-3);
    out.push_back({"5000 speeds", k.dump(), "speeds[1024]: an array of more than 1024"});
  }
  {
    auto k = j;
    k["label"] = std::string(100'000, 'x');
    out.push_back({"a 100 kB label", k.dump(), "label: a string of 100000 bytes"});
  }
  {
    auto k = j;
    k["Y"][3][1][2] = 1e300;
    out.push_back({"an absurd number", k.dump(), "key 'Y[3][1][2]'"});
  }
  {
    std::string t = valid;
    t.replace(t.find("\"v_min\": ") + 9, 3, "1e999");
    out.push_back({"an overflowing literal", t, "key 'design.v_min'"});
  }
  {
    std::string bytes;
    for (int i = 1; i < 5000; ++i) bytes.push_back(static_cast<char>((i * 7919) % 255 + 1));
    out.push_back({"binary noise", bytes, "not valid JSON"});
  }
  out.push_back({"an empty document", "", "not valid JSON"});
  return out;
}

void RunHostilePushes(bus::Middleware middleware, int domain_id) {
  const std::string domain = std::to_string(domain_id);
  const std::string vendor(bus::ToString(middleware));
  const std::string dir = TempFile("hostile", "");
  std::filesystem::create_directories(dir);
  const std::string shipped = SourceDir() + "/gains/schedules/paper-prototype.json";
  const std::string active_id = gains::ParseGainScheduleFile(shipped).schedule_id;
  const std::string valid = gains::ReadGainScheduleFile(shipped);

  bus::BusOptions o;
  o.domain_id = domain_id;
  o.middleware = middleware;
  auto participant = bus::CreateParticipant(o);
  auto pushes = participant->CreateWriter<bus::GainSchedule>();
  auto acks = participant->CreateReader<bus::GainScheduleAck>();
  const std::string record = dir + "/run.csv";
  StallWitness witness;
  Process controller({BinDir() + "/riderless-controller", "--middleware", vendor, "--domain",
                      domain, "--gains", shipped, "--json", "--rt"});
  Process plant({BinDir() + "/riderless-plant", "--middleware", vendor, "--scenario",
                 "paper-controlled", "--mode", "realtime", "--domain", domain, "--duration",
                 "10", "--json", "--rt", "--record", record, "--record-legs"});
  ASSERT_TRUE(WaitUntil(
      [&] { return pushes->Status().matched_readers > 0 && acks->Status().matched_writers > 0; },
      30s, "the controller's gains reader and acknowledgement writer never matched the test's"))
      << controller.Describe();
  // Into the run first (the loop closed), then one push every 300 ms, as an attacker who
  // wants each one to be handled (a flood would only coalesce on the keep-last topic).
  ASSERT_TRUE(WaitUntil([&] { return Printed(plant, said::kPlantRunStarted); }, 30s,
                        "the plant never started its run"))
      << plant.Describe() << controller.Describe();

  std::uint64_t request_id = 1000;
  for (const Hostile& h : Documents(valid)) {
    std::this_thread::sleep_for(300ms);  // not synchronisation: the attacker's pace
    bus::GainSchedule msg;
    msg.bicycle_id = 1;
    msg.request_id = ++request_id;
    msg.schedule_id = "hostile";
    msg.document = h.document;
    ASSERT_TRUE(pushes->Write(msg)) << h.what;
    bool answered = false;
    bus::GainScheduleAck ack;
    const auto end = std::chrono::steady_clock::now() + 20s;
    while (!answered && std::chrono::steady_clock::now() < end) {
      if (!acks->Wait(50ms)) continue;
      while (acks->Take(ack)) {
        if (ack.request_id != msg.request_id) continue;
        answered = true;
        EXPECT_FALSE(ack.accepted) << h.what;
        EXPECT_NE(ack.reason.str().find("push " + std::to_string(msg.request_id)),
                  std::string::npos)
            << h.what << ": " << ack.reason.str();
        EXPECT_NE(ack.reason.str().find(h.reason), std::string::npos)
            << h.what << ": " << ack.reason.str();
        EXPECT_EQ(ack.active_schedule_id, active_id) << h.what;
        std::printf("%s (%zu bytes): refused: %s\n", h.what.c_str(), h.document.size(),
                    ack.reason.c_str());
        break;
      }
    }
    ASSERT_TRUE(answered) << h.what << ": no acknowledgement; " << controller.Describe();
    ASSERT_TRUE(controller.Running()) << h.what << ": " << controller.Describe();
  }
  ASSERT_TRUE(plant.Running()) << "the run ended before the pushes did: " << plant.Describe();
  ASSERT_EQ(plant.Wait(30s), 0) << plant.Describe();
  ASSERT_TRUE(controller.Running()) << controller.Describe();
  controller.Stop(SIGINT, 5s);
  const std::vector<Stall> stalls = witness.Stop();

  const auto p = nlohmann::json::parse(plant.StdoutLines().back());
  EXPECT_FALSE(p["fallen"].get<bool>()) << p.dump(2);
  EXPECT_LT(std::abs(p["phi_final_rad"].get<double>()), 0.2 * kDeg) << p.dump(2);

  const plant::Record rec = plant::ReadRecordFile(record);
  std::vector<MissedPeriod> misses;
  for (const plant::RecordedMiss& m : plant::MissedPeriods(rec, kPeriodNs)) {
    // With the legs of the period and the next one, so that a miss names the side that was
    // late (state out, to controller, compute, to plant; µs, nan: no command that period).
    const plant::RecordRow& r = rec.rows[m.row];
    const plant::RecordRow& n = rec.rows[std::min(m.row + 1, rec.rows.size() - 1)];
    char what[320];
    std::snprintf(what, sizeof what,
                  "t = %.2f s: %s; legs %.0f/%.0f/%.0f/%.0f us, next period's %.0f/%.0f/%.0f/%.0f",
                  r.t, m.skipped ? "overran" : "command late or missing", r.state_out_us,
                  r.to_controller_us, r.compute_us, r.to_plant_us, n.state_out_us,
                  n.to_controller_us, n.compute_us, n.to_plant_us);
    misses.push_back({m.start_ns, what});
  }
  const MissVerdict verdict = ExplainMisses(misses, stalls, kPeriodNs);
  std::printf("%s: periods missed %zu, of them in a machine stall %zu\n", vendor.c_str(),
              misses.size(), verdict.explained.size());
  for (const auto& m : verdict.unexplained) ADD_FAILURE() << "missed, machine running: " << m.what;
  EXPECT_LE(verdict.explained.size(), kMaxStalledPeriods);

  const auto c = nlohmann::json::parse(controller.StdoutLines().back());
  EXPECT_EQ(c["schedules_accepted"], 1) << c.dump(2);
  EXPECT_EQ(c["schedules_rejected"], Documents(valid).size()) << c.dump(2);
  EXPECT_EQ(c["active_schedule_id"], active_id);
  std::filesystem::remove_all(dir);
}

TEST(HostileGains, FastDdsControllerRefusesEachAndKeepsBalancing) {
  RunHostilePushes(bus::Middleware::kFastDds, kDomainHostileGains);
}

TEST(HostileGains, CycloneDdsControllerRefusesEachAndKeepsBalancing) {
  RunHostilePushes(bus::Middleware::kCycloneDds, kDomainHostileGains + 1);
}

}  // namespace
}  // namespace riderless::testing
