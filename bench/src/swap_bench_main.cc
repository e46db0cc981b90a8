// riderless-bench-swaps: what a live gain swap costs. Starts a real-time plant and a
// controller on this machine and lets the bicycle balance for a quiet phase (the baseline),
// then pushes N schedules over riderless/gains in a swap phase of the same length, and
// measures on this process's clock:
//   push → acknowledgement, push → first Command that carries the new schedule id,
// and, per phase from the plant's record, the periods whose command was late or missing, the
// command latency and its legs — so the swap phase reads as a ratio to the quiet one. A stall
// witness (riderless/process/stall_witness.h) tells the periods the machine itself stood
// still in from the ones the services missed.
//
//   riderless-bench-swaps [--swaps 100] [--interval-ms 100] [--middleware X] [--domain D] [--rt]

#include <signal.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/plant/recorder.h"
#include "riderless/process/data_dir.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/stats/latency_histogram.h"
#include "riderless/process/stall_witness.h"
#include "run_phase.h"

namespace {

using namespace riderless;
using namespace std::chrono_literals;
using bench::kPeriodNs;
using bench::Phase;

struct Options {
  bus::BusOptions bus;
  int swaps = 100;
  double interval_ms = 100;
  std::string gains;  // default: the shipped schedule (process::DataFile)
  bool rt = false;
  std::string record;  // keep the plant's record here (default: a temporary file, removed)
};

// Two schedules that differ only in id, so every swap is a real switch of schedule.
// Each is kept with its serialized document, as pushed on riderless/gains.
struct Schedules {
  gains::GainSchedule a, b;
  std::string doc_a, doc_b;
};

// Reads the schedule at `path` and makes its twin with another id (see Schedules).
Schedules MakeSchedules(const std::string& path) {
  Schedules s;
  s.a = gains::ParseGainScheduleFile(path);
  s.b = s.a;
  s.b.label = s.a.label + "-alt";
  s.b.schedule_id = gains::ComputeScheduleId(s.b);
  s.doc_a = gains::SerializeGainSchedule(s.a);
  s.doc_b = gains::SerializeGainSchedule(s.b);
  return s;
}

// Where the plant keeps its per-period record: --record, or a temporary file of this process.
std::string RecordPath(const Options& o) {
  return o.record.empty() ? (std::filesystem::temp_directory_path() /
                             ("riderless-bench-swaps-" + std::to_string(::getpid()) + ".csv"))
                                .string()
                          : o.record;
}

// The command lines of the controller and the plant this bench starts, on the same bus (and
// security) as the bench itself.
struct ChildCommands {
  std::vector<std::string> controller, plant;
};

// Builds both command lines from the bench's own options, so the three share one bus.
ChildCommands MakeChildCommands(const Options& o, const std::string& dir, const std::string& record,
                                double run_s) {
  const std::string mw(bus::ToString(o.bus.middleware)), domain = std::to_string(o.bus.domain_id);
  ChildCommands c;
  c.controller = {dir + "/riderless-controller", "--middleware", mw, "--domain",
                  domain, "--gains", o.gains, "--json"};
  c.plant = {dir + "/riderless-plant", "--middleware", mw, "--domain",
             domain, "--scenario", "paper-controlled", "--mode",
             "realtime", "--duration", std::to_string(run_s), "--json",
             "--record", record, "--record-legs"};
  if (o.rt) {
    c.controller.push_back("--rt");
    c.plant.push_back("--rt");
  }
  if (!o.bus.security.directory.empty()) {
    c.controller.insert(c.controller.end(), {"--security", o.bus.security.directory});
    c.plant.insert(c.plant.end(), {"--security", o.bus.security.directory});
  }
  return c;
}

// Until commands flow: the plant has found the controller and the run is on.
// Throws (with the plant's account) when they do not within 20 s.
void AwaitCommands(bus::Reader<bus::Command>& commands, const process::ChildProcess& plant) {
  bus::Command cmd;
  const auto start_deadline = std::chrono::steady_clock::now() + 20s;
  bool flowing = false;
  while (!flowing && std::chrono::steady_clock::now() < start_deadline) {
    if (commands.Wait(100ms)) flowing = commands.Take(cmd) && !cmd.failsafe;
  }
  if (!flowing) throw std::runtime_error("no commands on the bus: " + plant.Describe());
}

// What the swap phase measured on this process's clock, for the report.
struct SwapResults {
  stats::LatencyHistogram to_ack{10'000'000}, to_command{10'000'000};
  int accepted = 0, timeouts = 0;
};

// The bus endpoints the swap phase pushes on and listens to.
struct SwapEndpoints {
  bus::Writer<bus::GainSchedule>& pushes;
  bus::Reader<bus::GainScheduleAck>& acks;
  bus::Reader<bus::Command>& commands;
};

// Waits (up to 10 s from `t0`) for push `msg`'s acknowledgement and for the first command
// that carries its schedule, timing both; a push with either missing is a timeout.
void AwaitSwap(const SwapEndpoints& ep, const bus::GainSchedule& msg, std::int64_t t0,
               SwapResults* r) {
  bool acked = false, applied = false;
  bus::GainScheduleAck ack;
  bus::Command cmd;
  const std::int64_t give_up = t0 + 10'000'000'000;
  while ((!acked || !applied) && bus::MonotonicNowNs() < give_up) {
    while (!acked && ep.acks.Take(ack)) {
      if (ack.request_id == msg.request_id) {
        acked = true;
        r->accepted += ack.accepted ? 1 : 0;
        r->to_ack.Record(bus::MonotonicNowNs() - t0);
      }
    }
    while (!applied && ep.commands.Take(cmd)) {
      if (cmd.schedule_id == msg.schedule_id) {
        applied = true;
        r->to_command.Record(bus::MonotonicNowNs() - t0);
      }
    }
    (void)ep.commands.Wait(1ms);  // the Takes above say what came
  }
  if (!acked || !applied) ++r->timeouts;
}

// The swap phase: one push every --interval-ms, alternating between the two schedules, with
// the progress on stderr.
SwapResults PushSwaps(const Options& o, const Schedules& sch, const SwapEndpoints& ep) {
  SwapResults r;
  for (int i = 0; i < o.swaps; ++i) {
    const auto next = std::chrono::steady_clock::now() +
                      std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                          std::chrono::duration<double, std::milli>(o.interval_ms));
    const gains::GainSchedule& s = i % 2 == 0 ? sch.b : sch.a;
    bus::GainSchedule msg;
    msg.bicycle_id = 1;
    msg.request_id = 1000 + static_cast<std::uint64_t>(i);
    msg.schedule_id = s.schedule_id;
    msg.document = i % 2 == 0 ? sch.doc_b : sch.doc_a;
    const std::int64_t t0 = bus::MonotonicNowNs();
    if (!ep.pushes.Write(msg)) {
      throw std::runtime_error("the middleware refused push " + std::to_string(msg.request_id));
    }
    AwaitSwap(ep, msg, t0, &r);
    std::cerr << "\rswap " << (i + 1) << "/" << o.swaps << std::flush;
    std::this_thread::sleep_until(next);
  }
  std::cerr << "\n";
  return r;
}

// The plant's record cut into the quiet phase, the swap phase and the whole run, so that the
// swap phase can be read against the quiet one.
struct Phases {
  nlohmann::json quiet, swapping, whole;
};

// Cuts the record at the phases' boundaries, each with the periods it missed and its stalls.
Phases MeasurePhases(const plant::Record& rec, const std::vector<process::Stall>& stalls,
                     std::int64_t quiet_begin, std::int64_t swaps_begin, std::int64_t swaps_end) {
  const std::vector<plant::RecordedMiss> missed = plant::MissedPeriods(rec, kPeriodNs);
  Phases ph;
  ph.quiet = Phase(rec, missed, quiet_begin, swaps_begin, stalls);
  ph.swapping = Phase(rec, missed, swaps_begin, swaps_end, stalls);
  ph.whole = Phase(rec, missed, std::numeric_limits<std::int64_t>::min(),
                   std::numeric_limits<std::int64_t>::max(), stalls);
  return ph;
}

// The machine's own stalls in the report, so the misses can be weighed against them.
nlohmann::json StallSummary(const std::vector<process::Stall>& stalls, bool witness_realtime) {
  std::int64_t longest = 0, over_5ms = 0;
  for (const auto& st : stalls) {
    longest = std::max(longest, st.length_ns());
    over_5ms += st.length_ns() >= 5'000'000 ? 1 : 0;
  }
  return {{"witness_realtime", witness_realtime},
          {"over_0_5ms", stalls.size()},
          {"over_5ms", over_5ms},
          {"longest_ms", static_cast<double>(longest) / 1e6}};
}

// The plant's own count of the run (its last JSON line), or null if it printed none.
nlohmann::json PlantSummary(const process::ChildProcess& plant) {
  const auto plant_lines = plant.StdoutLines();
  const nlohmann::json ps = plant_lines.empty() ? nlohmann::json(nullptr)
                                                : nlohmann::json::parse(plant_lines.back());
  return ps.is_object() ? nlohmann::json{{"periods", ps["periods"]},
                                         {"late_commands", ps["late_commands"]},
                                         {"missing_commands", ps["missing_commands"]},
                                         {"period_overruns", ps["period_overruns"]},
                                         {"fallen", ps["fallen"]}}
                        : nlohmann::json(nullptr);
}

// A histogram in the report's form: milliseconds, with how many it holds.
nlohmann::json Ms(const stats::LatencyHistogram& h) {
  return nlohmann::json{{"p50", h.PercentileUs(0.5) / 1e3},
                        {"p99", h.PercentileUs(0.99) / 1e3},
                        {"max", h.MaxUs() / 1e3},
                        {"count", h.count()}};
}

// The report printed on stdout: the swaps' timings, each phase, the swap phase over the quiet
// one, the machine's stalls and the plant's own count.
nlohmann::json MakeSwapReport(const Options& o, const SwapResults& r, const Phases& ph,
                              const nlohmann::json& stalls, const nlohmann::json& plant) {
  const nlohmann::json& quiet = ph.quiet;
  const nlohmann::json& swapping = ph.swapping;
  auto ratio = [&](const char* leg, const char* pct) {
    const double q = quiet[leg][pct].get<double>();
    return q > 0 ? swapping[leg][pct].get<double>() / q : 0.0;
  };
  nlohmann::json out = {
      {"middleware", std::string(bus::ToString(o.bus.middleware))},
      {"swaps", o.swaps},
      {"accepted", r.accepted},
      {"timeouts", r.timeouts},
      {"push_to_ack_ms", Ms(r.to_ack)},
      {"push_to_first_command_ms", Ms(r.to_command)},
      {"quiet", quiet},
      {"swapping", swapping},
      {"whole_run", ph.whole},
      {"swapping_over_quiet",
       {{"latency_p50", ratio("latency_us", "p50")},
        {"latency_p99", ratio("latency_us", "p99")},
        {"to_controller_p99", ratio("to_controller_us", "p99")},
        {"compute_p99", ratio("compute_us", "p99")}}},
      {"machine_stalls", stalls},
      {"plant", plant},
  };
  // The number: the periods missed while the swaps went on.
  out["deadline_misses"] = swapping["deadline_misses"];
  return out;
}

int Run(const Options& o) {
  const Schedules schedules = MakeSchedules(o.gains);
  const std::string dir = process::ExecutableDir();
  // A quiet phase as long as the swap phase, then the swaps, with room to start and end.
  const double phase_s = o.swaps * o.interval_ms / 1000.0;
  const double run_s = 2 * phase_s + 6.0;
  const std::string record = RecordPath(o);
  const ChildCommands children = MakeChildCommands(o, dir, record, run_s);
  process::StallWitness witness;
  process::ChildProcess controller(children.controller);
  process::ChildProcess plant_p(children.plant);

  auto participant = bus::CreateParticipant(o.bus);
  auto pushes = participant->CreateWriter<bus::GainSchedule>({.bicycle_id = 1});
  auto acks = participant->CreateReader<bus::GainScheduleAck>({.bicycle_id = 1});
  auto commands = participant->CreateReader<bus::Command>({.bicycle_id = 1});
  AwaitCommands(*commands, plant_p);
  std::this_thread::sleep_for(500ms);
  const std::int64_t quiet_begin = bus::MonotonicNowNs();
  std::cerr << "quiet phase, " << phase_s << " s\n";
  std::this_thread::sleep_for(std::chrono::duration<double>(phase_s));
  const std::int64_t swaps_begin = bus::MonotonicNowNs();

  const SwapResults swaps = PushSwaps(o, schedules, SwapEndpoints{*pushes, *acks, *commands});
  const std::int64_t swaps_end = bus::MonotonicNowNs();
  plant_p.Wait(std::chrono::milliseconds(static_cast<int>(run_s * 1000) + 30'000));
  controller.Stop(SIGINT, 5s);
  const std::vector<process::Stall> stalls = witness.Stop();
  const plant::Record rec = plant::ReadRecordFile(record);
  if (o.record.empty()) std::filesystem::remove(record);
  const Phases phases = MeasurePhases(rec, stalls, quiet_begin, swaps_begin, swaps_end);
  const nlohmann::json stall_summary = StallSummary(stalls, witness.realtime());
  const nlohmann::json plant_summary = PlantSummary(plant_p);
  std::cout << MakeSwapReport(o, swaps, phases, stall_summary, plant_summary).dump() << std::endl;
  return swaps.timeouts == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return process::RunMain("riderless-bench-swaps", [&] {
    CLI::App app{"riderless-bench-swaps: push N gain schedules during a real-time run and "
                 "measure push → ack, push → first command with the new schedule, and the "
                 "periods missed",
                 "riderless-bench-swaps"};
    app.footer("Exit status: 0 every push was acknowledged; 1 a push had no acknowledgement or a "
               "step failed (said on stderr); 2 usage.");
    Options o;
    // It pushes gains and watches the commands: the operator's rights.
    bus::AddBusOptions(app, o.bus, "operator");
    app.add_option("--swaps", o.swaps, "schedules to push")->check(CLI::Range(1, 100000))->capture_default_str();
    app.add_option("--interval-ms", o.interval_ms, "time between pushes")->check(CLI::Range(1.0, 60000.0))->capture_default_str();
    app.add_option("--gains", o.gains, "the schedule to swap (and a copy of it with another id; default: the shipped one)");
    app.add_flag("--rt", o.rt, "plant and controller loops ask for SCHED_FIFO");
    app.add_option("--record", o.record, "keep the plant's per-period record in this CSV file");
    process::ParseOrExit(app, argc, argv);
    if (o.gains.empty()) o.gains = process::DataFile("gains/schedules/paper-prototype.json");
    return Run(o);
  });
}
