#pragma once

// The scripted controllers and the fixture of the arbitration rule's tests (issue 24):
// command_arbiter_test.cc (charge, failover, order) and command_arbiter_hostile_test.cc
// (impostors, floods, a full table, invalid input).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "riderless/plant/command_arbiter.h"

namespace riderless::plant::arbiter_testing {

using bus::Command;
using bus::WriterId;

inline constexpr std::int64_t kPeriodNs = 10'000'000;
inline std::int64_t TimeOf(std::uint64_t seq) {
  return 1'000'000'000 + static_cast<std::int64_t>(seq) * kPeriodNs;
}
// What every honest controller computes for state `seq` (a stand-in for K(v)·x).
inline double Law(std::uint64_t seq) { return 0.5 * std::sin(0.07 * static_cast<double>(seq)); }

inline WriterId Writer(std::uint16_t n) {
  WriterId w;
  w.guid[0] = 0x01;
  w.guid[10] = static_cast<std::uint8_t>(n >> 8);
  w.guid[11] = static_cast<std::uint8_t>(n);
  w.guid[15] = 0x02;
  return w;
}

struct Controller {
  WriterId id;
  std::uint32_t source_id;
  std::int32_t strength;
  double gain = 1;  // times the law: another schedule, or a swap under way
  double bias = 0;  // added: an impostor
  std::string schedule = "paper";
  Command Answer(std::uint64_t seq) const {
    return {.bicycle_id = 1, .source_id = source_id, .state_sequence_number = seq,
            .state_sample_time_ns = TimeOf(seq), .torque = gain * Law(seq) + bias,
            .schedule_id = std::string_view(schedule), .ownership_strength = strength};
  }
};

class CommandArbiterTest : public ::testing::Test {
 protected:
  CommandArbiter arbiter;
  std::uint64_t seq = 0;  // the period's state
  Controller primary{Writer(1), 11, 100}, standby{Writer(2), 22, 50};

  void Begin() {
    ++seq;
    arbiter.BeginPeriod(seq, TimeOf(seq));
  }
  void Send(const Controller& c) { arbiter.Offer(c.id, c.Answer(seq)); }
  Decision Period(std::initializer_list<const Controller*> answering) {
    Begin();
    for (const Controller* c : answering) Send(*c);
    return arbiter.Decide();
  }
  // Runs `n` periods; returns in how many `applied`'s answer to that period's state was.
  int Run(int n, std::initializer_list<const Controller*> answering, const Controller& applied) {
    int ok = 0;
    for (int k = 0; k < n; ++k) {
      const Decision d = Period(answering);
      ok += d.fresh() && d.writer == applied.id && d.command == applied.Answer(seq);
    }
    return ok;
  }
  // Both controllers up, the primary in charge, the standby vetted.
  void Running() {
    ASSERT_EQ(Run(1, {&primary}, primary), 1);
    ASSERT_EQ(Run(30, {&primary, &standby}, primary), 30);
    ASSERT_EQ(Report(standby).standing, Standing::kVetted);
  }
  WriterReport Report(const Controller& c) const {
    std::array<WriterReport, CommandArbiter::kCapacity> all;
    const std::size_t n = arbiter.Writers(all);
    for (std::size_t i = 0; i < n; ++i) if (all[i].writer == c.id) return all[i];
    ADD_FAILURE() << "no report for " << c.id.ToString();
    return {};
  }
};

}  // namespace riderless::plant::arbiter_testing
