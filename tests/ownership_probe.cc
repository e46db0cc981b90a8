// ownership_probe: the command topic's OWNERSHIP as a separate process sees it, for the
// ownership tests (tests/ownership_test.cc) and for measuring the vendors by hand.
//
//   ownership_probe command --strength S --id N     a Command every 10 ms, source_id N
//   ownership_probe watch                           prints who it takes commands from
//   ownership_probe intrude --strength S --torque U answers every State with torque U, as a
//     [--id N] [--rate HZ]                          foreign commander would (claiming
//                                                   source_id N: a forger); with --rate, HZ
//                                                   answers a second to the newest state
//                                                   (a flood); prints {"answered",
//                                                   "refused"} at the end
//
// watch prints one JSON line each time the writer of the samples it takes changes
// ({"t_ms", "source_id", "writer", "strength", "gap_ms"}: gap_ms since the previous sample
// of any writer), then {"summary": {source_id: samples, ...}} at the end.

#include <chrono>
#include <iostream>
#include <map>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/process/cli.h"
#include "riderless/process/shutdown.h"

using namespace riderless::bus;

namespace {

int RunCommand(Participant& p, std::int32_t strength, std::uint32_t id, double seconds) {
  auto w = p.CreateWriter<riderless::bus::Command>({strength});
  riderless::bus::Command c;
  c.bicycle_id = 1;
  c.source_id = id;
  c.ownership_strength = strength;
  const std::int64_t end = MonotonicNowNs() + static_cast<std::int64_t>(seconds * 1e9);
  std::int64_t next = MonotonicNowNs();
  std::uint64_t refused = 0;
  for (std::uint64_t k = 0; MonotonicNowNs() < end && !riderless::process::ShutdownRequested();
       ++k) {
    c.state_sequence_number = k;
    c.sent_time_ns = MonotonicNowNs();
    if (!w->Write(c)) ++refused;
    next += 10'000'000;
    // Not synchronisation: the commands' pace, one every 10 ms.
    std::this_thread::sleep_for(std::chrono::nanoseconds(next - MonotonicNowNs()));
  }
  if (refused > 0) {
    std::cerr << "ownership_probe: " << refused << " commands refused by the middleware\n";
  }
  return 0;
}

int Intrude(Participant& p, std::int32_t strength, std::uint32_t id, double torque,
            double seconds, double rate_hz) {
  auto states = p.CreateReader<State>();
  auto commands = p.CreateWriter<riderless::bus::Command>({strength});
  const std::int64_t end = MonotonicNowNs() + static_cast<std::int64_t>(seconds * 1e9);
  State s;
  bool have_state = false;
  riderless::bus::Command c;
  c.source_id = id;
  c.ownership_strength = strength;
  c.schedule_id = "intruder";
  std::uint64_t answered = 0, refused = 0;  // answers written; answers the middleware refused
  const auto answer = [&] {
    c.bicycle_id = s.bicycle_id;
    c.state_sequence_number = s.sequence_number;
    c.state_sample_time_ns = s.sample_time_ns;
    c.torque = c.torque_unsaturated = torque;
    c.sent_time_ns = MonotonicNowNs();
    if (commands->Write(c)) {
      ++answered;
    } else {
      ++refused;
    }
  };
  const std::int64_t step = rate_hz > 0 ? static_cast<std::int64_t>(1e9 / rate_hz) : 0;
  std::int64_t next = MonotonicNowNs();
  while (MonotonicNowNs() < end && !riderless::process::ShutdownRequested()) {
    if (step == 0) {
      if (!states->Wait(std::chrono::milliseconds(20))) continue;
      while (states->Take(s)) answer();
      continue;
    }
    while (states->Take(s)) have_state = true;
    if (have_state) answer();
    next += step;
    // Not synchronisation: the flood's pace.
    std::this_thread::sleep_for(std::chrono::nanoseconds(next - MonotonicNowNs()));
  }
  if (refused > 0) {
    std::cerr << "ownership_probe: " << refused << " answers refused by the middleware\n";
  }
  std::cout << nlohmann::json{{"answered", answered}, {"refused", refused}}.dump() << std::endl;
  return 0;
}

int Watch(Participant& p, double seconds) {
  auto r = p.CreateReader<riderless::bus::Command>(
      {.bicycle_id = 1, .name_writers_ahead = true});
  std::map<std::uint32_t, std::uint64_t> counts;
  WriterId current;
  std::int64_t last_ns = 0;
  const std::int64_t start = MonotonicNowNs();
  const std::int64_t end = start + static_cast<std::int64_t>(seconds * 1e9);
  riderless::bus::Command c;
  SampleInfo info;
  while (MonotonicNowNs() < end && !riderless::process::ShutdownRequested()) {
    if (!r->Wait(std::chrono::milliseconds(5))) continue;
    while (r->Take(c, info)) {
      const std::int64_t now = MonotonicNowNs();
      const std::int32_t strength = info.ownership_strength.value_or(c.ownership_strength);
      ++counts[c.source_id];
      if (!(info.writer == current)) {
        std::cout << nlohmann::json{{"t_ms", (now - start) / 1e6},
                                    {"source_id", c.source_id},
                                    {"writer", info.writer.ToString()},
                                    {"strength", strength},
                                    {"gap_ms", last_ns == 0 ? 0.0 : (now - last_ns) / 1e6}}
                         .dump()
                  << std::endl;
        current = info.writer;
      }
      last_ns = now;
    }
  }
  nlohmann::json summary = nlohmann::json::object();
  for (const auto& [id, n] : counts) summary[std::to_string(id)] = n;
  std::cout << nlohmann::json{{"summary", summary}}.dump() << std::endl;
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return riderless::process::RunMain("ownership_probe", [&] {
    CLI::App app{"ownership_probe: who owns the command topic", "ownership_probe"};
    BusOptions bus;
    AddBusOptions(app, bus);
    std::string role;
    std::int32_t strength = 0;
    std::uint32_t id = 1;
    double seconds = 10;
    double torque = 1.5;
    double rate_hz = 0;
    app.add_option("role", role, "command | watch | intrude")
        ->required()
        ->check(CLI::IsMember({"command", "watch", "intrude"}));
    app.add_option("--torque", torque, "intrude: the torque of every answer, N·m");
    app.add_option("--strength", strength, "OWNERSHIP_STRENGTH of the command writer");
    app.add_option("--id", id, "source_id in the commands");
    app.add_option("--seconds", seconds, "run this long");
    app.add_option("--rate", rate_hz, "intrude: answers a second, to the newest state (0: one per State)");
    riderless::process::ParseOrExit(app, argc, argv);
    riderless::process::InstallShutdownHandlers();
    auto p = CreateParticipant(bus);
    if (role == "command") return RunCommand(*p, strength, id, seconds);
    if (role == "intrude") return Intrude(*p, strength, id, torque, seconds, rate_hz);
    return Watch(*p, seconds);
  });
}
