// riderless-bench-swaps: what a live gain swap costs. Starts a real-time plant and a
// controller on this machine and lets the bicycle balance for a quiet phase (the baseline),
// then pushes N schedules over riderless/gains in a swap phase of the same length, and
// measures on this process's clock:
//   push → acknowledgement, push → first Command that carries the new schedule id,
// and, per phase from the plant's record, the periods whose command was late or missing, the
// command latency and its legs — so the swap phase reads as a ratio to the quiet one. A stall
// witness (riderless/service/stall_witness.h) tells the periods the machine itself stood
// still in from the ones the services missed.
//
//   riderless-bench-swaps [--swaps 100] [--interval-ms 100] [--middleware X] [--domain D] [--rt]

#include <signal.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/service/child_process.h"
#include "riderless/service/cli.h"
#include "riderless/service/latency_histogram.h"
#include "riderless/service/stall_witness.h"

namespace {

using namespace riderless;
using namespace std::chrono_literals;

struct Options {
  bus::BusOptions bus;
  int swaps = 100;
  double interval_ms = 100;
  std::string gains = RIDERLESS_DEFAULT_GAINS;
  bool rt = false;
  std::string record;  // keep the plant's record here (default: a temporary file, removed)
};

constexpr std::int64_t kPeriodNs = 10'000'000;
constexpr std::int64_t kStallExcuseNs = kPeriodNs / 2;  // as the live-swap test

/// One row of the plant's record (--record-legs), the columns this bench reads.
struct Period {
  std::int64_t start_ns;
  double latency_us, to_controller_us, compute_us, to_plant_us;
  bool missed;  // the plant counted its command late or missing
};

std::vector<Period> ReadPlantRecord(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    for (std::string n; std::getline(ss, n, ',');) names.push_back(n);
  }
  auto col = [&](const char* name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::runtime_error(path + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t c_lat = col("latency_us"), c_ctl = col("to_controller_us"),
                    c_cmp = col("compute_us"), c_plt = col("to_plant_us"),
                    c_start = col("period_start_ns"), c_command = col("command");
  std::vector<Period> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != names.size()) continue;  // a row cut short by a killed run
    auto num = [&](std::size_t i) { return f[i] == "nan" ? NAN : std::stod(f[i]); };
    rows.push_back({std::stoll(f[c_start]), num(c_lat), num(c_ctl), num(c_cmp), num(c_plt),
                    f[c_command] != "fresh"});
  }
  return rows;
}

/// The periods that started in [begin, end): misses — late or missing commands, and periods
/// the plant skipped after an overrun (gaps in the starts) — and how many fell in a machine
/// stall, the latency and its legs.
nlohmann::json Phase(const std::vector<Period>& rows, std::int64_t begin, std::int64_t end,
                     const std::vector<service::Stall>& stalls) {
  service::LatencyHistogram lat(100'000), to_ctl(100'000), cmp(100'000), to_plant(100'000);
  std::vector<service::MissedPeriod> misses;
  std::uint64_t periods = 0;
  const auto ns = [](double us) { return static_cast<std::int64_t>(std::max(0.0, us) * 1e3); };
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Period& p = rows[i];
    if (p.start_ns < begin || p.start_ns >= end) continue;
    ++periods;
    if (i > 0 && p.start_ns - rows[i - 1].start_ns > kPeriodNs * 3 / 2) {
      // Judged by the period that overran: what made it run past its end happened in it.
      misses.push_back({rows[i - 1].start_ns, ""});
    }
    if (p.missed) misses.push_back({p.start_ns, ""});
    if (std::isnan(p.latency_us)) continue;
    lat.Record(ns(p.latency_us));
    to_ctl.Record(ns(p.to_controller_us));
    cmp.Record(ns(p.compute_us));
    to_plant.Record(ns(p.to_plant_us));
  }
  const auto v = service::ExplainMisses(misses, stalls, kPeriodNs, kStallExcuseNs);
  auto us = [](const service::LatencyHistogram& h) {
    return nlohmann::json{{"p50", h.PercentileUs(0.5)}, {"p99", h.PercentileUs(0.99)},
                          {"max", h.MaxUs()}};
  };
  return {{"seconds", static_cast<double>(end - begin) / 1e9},
          {"periods", periods},
          {"deadline_misses", misses.size()},
          {"misses_in_machine_stall", v.explained.size()},
          {"misses_machine_running", v.unexplained.size()},
          {"latency_us", us(lat)},
          {"to_controller_us", us(to_ctl)},
          {"compute_us", us(cmp)},
          {"to_plant_us", us(to_plant)}};
}

int Run(const Options& o) {
  // Two schedules that differ only in id, so every swap is a real switch of schedule.
  gains::GainSchedule a = gains::ParseGainScheduleFile(o.gains);
  gains::GainSchedule b = a;
  b.label = a.label + "-alt";
  b.schedule_id = gains::ComputeScheduleId(b);
  const std::string doc_a = gains::SerializeGainSchedule(a), doc_b = gains::SerializeGainSchedule(b);

  const std::string dir = service::ExecutableDir();
  const std::string mw(bus::ToString(o.bus.middleware)), domain = std::to_string(o.bus.domain_id);
  std::vector<std::string> ctl = {dir + "/riderless-controller", "--middleware", mw, "--domain",
                                  domain, "--gains", o.gains, "--json"};
  // A quiet phase as long as the swap phase, then the swaps, with room to start and end.
  const double phase_s = o.swaps * o.interval_ms / 1000.0;
  const double run_s = 2 * phase_s + 6.0;
  const std::string record =
      o.record.empty() ? (std::filesystem::temp_directory_path() /
                          ("riderless-bench-swaps-" + std::to_string(::getpid()) + ".csv"))
                             .string()
                       : o.record;
  std::vector<std::string> plant = {dir + "/riderless-plant", "--middleware", mw, "--domain",
                                    domain, "--scenario", "paper-controlled", "--mode",
                                    "realtime", "--duration", std::to_string(run_s), "--json",
                                    "--record", record, "--record-legs"};
  if (o.rt) {
    ctl.push_back("--rt");
    plant.push_back("--rt");
  }
  service::StallWitness witness;
  service::ChildProcess controller(ctl);
  service::ChildProcess plant_p(plant);

  auto participant = bus::CreateParticipant(o.bus);
  auto pushes = participant->CreateWriter<bus::GainSchedule>();
  auto acks = participant->CreateReader<bus::GainScheduleAck>();
  auto commands = participant->CreateReader<bus::Command>();
  // Until commands flow: the plant has found the controller and the run is on.
  bus::Command cmd;
  const auto start_deadline = std::chrono::steady_clock::now() + 20s;
  bool flowing = false;
  while (!flowing && std::chrono::steady_clock::now() < start_deadline) {
    if (commands->Wait(100ms)) flowing = commands->Take(cmd) && !cmd.failsafe;
  }
  if (!flowing) throw std::runtime_error("no commands on the bus: " + plant_p.Describe());
  std::this_thread::sleep_for(500ms);
  const std::int64_t quiet_begin = bus::MonotonicNowNs();
  std::cerr << "quiet phase, " << phase_s << " s\n";
  std::this_thread::sleep_for(std::chrono::duration<double>(phase_s));
  const std::int64_t swaps_begin = bus::MonotonicNowNs();

  service::LatencyHistogram to_ack(10'000'000), to_command(10'000'000);
  int accepted = 0, timeouts = 0;
  for (int i = 0; i < o.swaps; ++i) {
    const auto next = std::chrono::steady_clock::now() +
                      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double, std::milli>(o.interval_ms));
    const gains::GainSchedule& s = i % 2 == 0 ? b : a;
    bus::GainSchedule msg;
    msg.bicycle_id = 1;
    msg.request_id = 1000 + static_cast<std::uint64_t>(i);
    msg.schedule_id = s.schedule_id;
    msg.document = i % 2 == 0 ? doc_b : doc_a;
    const std::int64_t t0 = bus::MonotonicNowNs();
    pushes->Write(msg);
    bool acked = false, applied = false;
    bus::GainScheduleAck ack;
    const std::int64_t give_up = t0 + 10'000'000'000;
    while ((!acked || !applied) && bus::MonotonicNowNs() < give_up) {
      while (!acked && acks->Take(ack)) {
        if (ack.request_id == msg.request_id) {
          acked = true;
          accepted += ack.accepted ? 1 : 0;
          to_ack.Record(bus::MonotonicNowNs() - t0);
        }
      }
      while (!applied && commands->Take(cmd)) {
        if (cmd.schedule_id == s.schedule_id) {
          applied = true;
          to_command.Record(bus::MonotonicNowNs() - t0);
        }
      }
      commands->Wait(1ms);
    }
    if (!acked || !applied) ++timeouts;
    std::cerr << "\rswap " << (i + 1) << "/" << o.swaps << std::flush;
    std::this_thread::sleep_until(next);
  }
  std::cerr << "\n";
  const std::int64_t swaps_end = bus::MonotonicNowNs();
  plant_p.Wait(std::chrono::milliseconds(static_cast<int>(run_s * 1000) + 30'000));
  controller.Stop(SIGINT, 5s);
  const std::vector<service::Stall> stalls = witness.Stop();
  const std::vector<Period> rows = ReadPlantRecord(record);
  if (o.record.empty()) std::filesystem::remove(record);
  const nlohmann::json quiet = Phase(rows, quiet_begin, swaps_begin, stalls);
  const nlohmann::json swapping = Phase(rows, swaps_begin, swaps_end, stalls);
  const nlohmann::json whole = Phase(rows, std::numeric_limits<std::int64_t>::min(),
                                     std::numeric_limits<std::int64_t>::max(), stalls);
  std::int64_t longest = 0, over_5ms = 0;
  for (const auto& st : stalls) {
    longest = std::max(longest, st.length_ns());
    over_5ms += st.length_ns() >= kStallExcuseNs ? 1 : 0;
  }
  auto ratio = [&](const char* leg, const char* pct) {
    const double q = quiet[leg][pct].get<double>();
    return q > 0 ? swapping[leg][pct].get<double>() / q : 0.0;
  };
  const auto plant_lines = plant_p.StdoutLines();
  const nlohmann::json ps = plant_lines.empty() ? nlohmann::json(nullptr)
                                                : nlohmann::json::parse(plant_lines.back());
  auto ms = [](const service::LatencyHistogram& h) {
    return nlohmann::json{{"p50", h.PercentileUs(0.5) / 1e3},
                          {"p99", h.PercentileUs(0.99) / 1e3},
                          {"max", h.MaxUs() / 1e3},
                          {"count", h.count()}};
  };
  nlohmann::json out = {
      {"middleware", mw},
      {"swaps", o.swaps},
      {"accepted", accepted},
      {"timeouts", timeouts},
      {"push_to_ack_ms", ms(to_ack)},
      {"push_to_first_command_ms", ms(to_command)},
      {"quiet", quiet},
      {"swapping", swapping},
      {"whole_run", whole},
      {"swapping_over_quiet",
       {{"latency_p50", ratio("latency_us", "p50")},
        {"latency_p99", ratio("latency_us", "p99")},
        {"to_controller_p99", ratio("to_controller_us", "p99")},
        {"compute_p99", ratio("compute_us", "p99")}}},
      {"machine_stalls",
       {{"witness_realtime", witness.realtime()},
        {"over_0_5ms", stalls.size()},
        {"over_5ms", over_5ms},
        {"longest_ms", static_cast<double>(longest) / 1e6}}},
      {"plant", ps.is_object() ? nlohmann::json{{"periods", ps["periods"]},
                                                {"late_commands", ps["late_commands"]},
                                                {"missing_commands", ps["missing_commands"]},
                                                {"period_overruns", ps["period_overruns"]},
                                                {"fallen", ps["fallen"]}}
                               : nlohmann::json(nullptr)},
  };
  // The number: the periods missed while the swaps went on.
  out["deadline_misses"] = swapping["deadline_misses"];
  std::cout << out.dump() << std::endl;
  return timeouts == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return service::RunMain("riderless-bench-swaps", [&] {
    CLI::App app{"riderless-bench-swaps: push N gain schedules during a real-time run and "
                 "measure push → ack, push → first command with the new schedule, and the "
                 "periods missed",
                 "riderless-bench-swaps"};
    Options o;
    bus::AddBusOptions(app, o.bus);
    app.add_option("--swaps", o.swaps, "schedules to push")->check(CLI::Range(1, 100000))->capture_default_str();
    app.add_option("--interval-ms", o.interval_ms, "time between pushes")->check(CLI::Range(1.0, 60000.0))->capture_default_str();
    app.add_option("--gains", o.gains, "the schedule to swap (and a copy of it with another id)")->capture_default_str();
    app.add_flag("--rt", o.rt, "plant and controller loops ask for SCHED_FIFO");
    app.add_option("--record", o.record, "keep the plant's per-period record in this CSV file");
    service::ParseOrExit(app, argc, argv);
    return Run(o);
  });
}
