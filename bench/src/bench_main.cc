// riderless-bench: latency and jitter measurement runs of a state/command ping-pong on each
// middleware and pairing, with ddsperf and cyclictest as the floor, measured in the same run.
// See bench/README.md.

#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "riderless/bench/baselines.h"
#include "riderless/bench/loop_bench.h"
#include "riderless/bench/ping_pong.h"
#include "riderless/bench/report.h"
#include "riderless/bus/bus.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/process/shutdown.h"
#include "riderless/process/stall_witness.h"

namespace {

using namespace riderless;
using namespace std::chrono_literals;
using nlohmann::ordered_json;

struct Options {
  bus::BusOptions bus;
  std::string role = "ping";
  int cycles = 1000;
  int warmup = 100;
  double period_ms = 10;
  double budget_ms = 0;
  std::string pairing;
  bool all_pairings = false;
  std::string pong = "spawn";
  std::uint32_t bicycle_id = 900;
  bool json = false;
  std::string out, csv, plot;
  bool baselines = true;
  double baseline_seconds = 0;
  int rt_priority = 0;
  bool mlock = true;
  bool stall_witness = true;
  double discovery_timeout_s = 20;
  bool quiet = false;
  bool loop = false;           // also the whole loop through the real services
  double duration_s = 0;       // pong
  bool die_with_parent = false;  // pong, when spawned
};

struct Pairing {
  bus::Middleware ping, pong;
  std::string Name() const {
    return std::string(bus::ToString(ping)) + ":" + std::string(bus::ToString(pong));
  }
};

Pairing ParsePairing(const std::string& s) {
  const auto colon = s.find(':');
  if (colon == std::string::npos) {
    throw std::invalid_argument("--pairing '" + s +
                                "': expected PING:PONG, e.g. fastdds:cyclonedds");
  }
  try {
    return {bus::ParseMiddleware(s.substr(0, colon)), bus::ParseMiddleware(s.substr(colon + 1))};
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--pairing '" + s + "': " + e.what());
  }
}

std::string SelfPath() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) throw std::runtime_error("cannot find this executable (/proc/self/exe)");
  return std::string(buf, static_cast<std::size_t>(n));
}

std::vector<std::string> BusArgs(const bus::BusOptions& b, bus::Middleware m) {
  std::vector<std::string> a = {"--middleware", std::string(bus::ToString(m)), "--domain",
                                std::to_string(b.domain_id), "--network",
                                b.network == bus::Network::kVendor ? "vendor" : "configured",
                                "--interface", b.interface_address, "--max-participants",
                                std::to_string(b.max_participant_index)};
  std::string peers;
  for (const auto& p : b.peers) peers += (peers.empty() ? "" : ",") + p;
  if (!peers.empty()) a.insert(a.end(), {"--peers", peers});
  if (!b.security.directory.empty()) {
    a.insert(a.end(), {"--security", b.security.directory, "--identity", b.security.identity});
  }
  return a;
}

/// The progress line on stderr: rewritten in place on a terminal, one line per 10 %
/// otherwise (logs stay short).
class ProgressLine {
 public:
  ProgressLine(std::string label, const bench::Progress& p, bool quiet)
      : label_(std::move(label)), p_(p), quiet_(quiet), tty_(::isatty(2) != 0) {
    if (!quiet_) thread_ = std::thread([this] { Loop(); });
  }
  ~ProgressLine() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    if (!quiet_) {
      Print();
      std::fputc('\n', stderr);
    }
  }

 private:
  void Loop() {
    int last_decile = -1;
    while (!stop_) {
      std::this_thread::sleep_for(tty_ ? 250ms : 100ms);
      const int total = p_.total.load();
      const int decile = total > 0 ? 10 * p_.done.load() / total : 0;
      if (tty_) {
        Print();
      } else if (decile != last_decile && !p_.discovering.load()) {
        last_decile = decile;
        Print();
        std::fputc('\n', stderr);
      }
    }
  }
  void Print() const {
    if (p_.discovering.load()) {
      std::fprintf(stderr, "%s[%s] discovering the pong...", tty_ ? "\r" : "", label_.c_str());
      return;
    }
    const int done = p_.done.load(), total = p_.total.load();
    const auto last = p_.last_latency_ns.load();
    std::fprintf(stderr, "%s[%s] %d/%d cycles (%3d%%)  latency last %.1f us  max %.1f us  misses %llu   ",
                 tty_ ? "\r" : "", label_.c_str(), done, total, total > 0 ? 100 * done / total : 0,
                 last < 0 ? 0.0 : static_cast<double>(last) / 1e3,
                 static_cast<double>(p_.max_latency_ns.load()) / 1e3,
                 static_cast<unsigned long long>(p_.misses.load()));
    std::fflush(stderr);
  }

  std::string label_;
  const bench::Progress& p_;
  bool quiet_, tty_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::string Label(const ordered_json& run) {
  const std::string kind = run.value("kind", std::string("ping-pong"));
  return (kind == "ping-pong" ? "" : kind.substr(5) + " ") + run["pairing"].get<std::string>();
}

void PrintHuman(const ordered_json& r) {
  auto fmt = [](const ordered_json& v, const char* f) {
    char b[32];
    if (v.is_number()) {
      std::snprintf(b, sizeof b, f, v.get<double>());
      return std::string(b);
    }
    return std::string("n/a");
  };
  auto num = [&](const ordered_json& v) { return fmt(v, "%.1f"); };
  auto ratio = [&](const ordered_json& v) { return fmt(v, "%.2f"); };
  std::fprintf(stderr, "\n%-24s %8s %7s %7s %9s %9s %9s %9s | %9s %9s | %8s %8s %8s %8s\n",
               "pairing", "cycles", "misses", "stalled", "lat p50", "p99", "p99.9", "max", "jit p99",
               "max", "p50/raw", "p99/raw", "p99/dds", "jit/ct");
  for (const auto& x : r["runs"]) {
    const std::string stalled = x.contains("misses_in_machine_stall")
                                    ? std::to_string(x["misses_in_machine_stall"].get<long long>())
                                    : std::string("n/a");
    std::fprintf(stderr, "%-24s %8llu %7llu %7s %9s %9s %9s %9s | %9s %9s | %8s %8s %8s %8s\n",
                 Label(x).c_str(), x["cycles"].get<unsigned long long>(),
                 x["deadline_misses"].get<unsigned long long>(), stalled.c_str(),
                 num(x["latency_us"]["p50"]).c_str(),
                 num(x["latency_us"]["p99"]).c_str(), num(x["latency_us"]["p99_9"]).c_str(),
                 num(x["latency_us"]["max"]).c_str(), num(x["jitter_us"]["p99"]).c_str(),
                 num(x["jitter_us"]["max"]).c_str(),
                 ratio(x["ratios"]["latency_p50_to_raw_rtt_p50"]).c_str(),
                 ratio(x["ratios"]["latency_p99_to_raw_rtt_p99"]).c_str(),
                 ratio(x["ratios"]["latency_p99_to_ddsperf_rtt_p99"]).c_str(),
                 ratio(x["ratios"]["jitter_p99_to_cyclictest_p99"]).c_str());
  }
  bool legs_header = false;
  for (const auto& x : r["runs"]) {
    if (!x.contains("legs_us")) continue;
    if (!legs_header) {
      std::fprintf(stderr, "\n%-24s %19s %19s %19s %19s   (p50 / p99, us)\n", "where the latency went",
                   "state out", "to controller", "compute", "to plant");
      legs_header = true;
    }
    auto leg = [&](const char* k) {
      return num(x["legs_us"][k]["p50"]) + " / " + num(x["legs_us"][k]["p99"]);
    };
    std::fprintf(stderr, "%-24s %19s %19s %19s %19s\n", Label(x).c_str(), leg("state_out").c_str(),
                 leg("to_controller").c_str(), leg("compute").c_str(), leg("to_plant").c_str());
  }
  const auto& b = r["baseline"];
  if (b["ddsperf_rtt_us"].is_object()) {
    std::fprintf(stderr, "ddsperf round trip (2 x printed): p50 %s us, p99 %s us\n",
                 num(b["ddsperf_rtt_us"]["p50"]).c_str(), num(b["ddsperf_rtt_us"]["p99"]).c_str());
  } else {
    std::fprintf(stderr, "ddsperf: %s\n", b["ddsperf"]["reason"].dump().c_str());
  }
  for (const auto& [pairing, f] : b["raw_rtt_us"].items()) {
    if (f.is_object()) {
      std::fprintf(stderr, "raw-API round trip %s: p50 %s us, p99 %s us\n", pairing.c_str(),
                   num(f["p50"]).c_str(), num(f["p99"]).c_str());
    } else {
      std::fprintf(stderr, "raw-API %s: %s\n", pairing.c_str(), b["raw"][pairing]["reason"].dump().c_str());
    }
  }
  if (b["cyclictest_us"].is_object()) {
    std::fprintf(stderr, "cyclictest: p99 %s us, max %s us\n", num(b["cyclictest_us"]["p99"]).c_str(),
                 num(b["cyclictest_us"]["max"]).c_str());
  } else {
    std::fprintf(stderr, "cyclictest: %s\n", b["cyclictest"]["reason"].dump().c_str());
  }
  std::fprintf(stderr, "(latency and jitter in us; ratios to the baselines measured just now; "
                       "stalled: misses in a period where a CPU stood still for half of it)\n");
}

int RunPongRole(const Options& o) {
  if (o.die_with_parent) ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  auto p = bus::CreateParticipant(o.bus);
  return bench::RunPong(*p, o.duration_s);
}

// The vendor pairings a run measures, from --all-pairings, --pairing or --middleware.
// Checked up front, so a wrong combination fails before anything is set up.
std::vector<Pairing> ChoosePairings(const Options& o) {
  std::vector<Pairing> pairings;
  if (o.all_pairings) {
    using M = bus::Middleware;
    pairings = {{M::kFastDds, M::kFastDds},
                {M::kCycloneDds, M::kCycloneDds},
                {M::kFastDds, M::kCycloneDds},
                {M::kCycloneDds, M::kFastDds}};
  } else if (!o.pairing.empty()) {
    pairings = {ParsePairing(o.pairing)};
  } else {
    pairings = {{o.bus.middleware, o.bus.middleware}};
  }
  if (o.pong == "external" && pairings.size() > 1) {
    throw std::invalid_argument(
        "--pong external measures one pairing: give --pairing, not --all-pairings");
  }
  return pairings;
}

// Real-time setup of the measuring thread, as far as permitted (reported either way).
// Returns the report's "setup" object, so a reader sees what the figures were measured under.
ordered_json SetUpMeasuringThread(const Options& o) {
  ordered_json setup;
  setup["host"] = [] {
    char h[256] = {};
    ::gethostname(h, sizeof h - 1);
    return std::string(h);
  }();
  setup["cpus"] = std::thread::hardware_concurrency();
  setup["cycles_requested"] = o.cycles;
  setup["warmup_cycles"] = o.warmup;
  setup["pong"] = o.pong;
  setup["domain"] = o.bus.domain_id;
  setup["network"] = o.bus.network == bus::Network::kVendor ? "vendor" : "configured";
  setup["interface"] = o.bus.interface_address;
  bool locked = false;
  if (o.mlock) locked = ::mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
  setup["mlock"] = locked;
  std::string policy = "SCHED_OTHER";
  if (o.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    if (::sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
      policy = "SCHED_FIFO " + std::to_string(o.rt_priority);
    } else {
      policy = "SCHED_OTHER (SCHED_FIFO " + std::to_string(o.rt_priority) + " not permitted)";
    }
  }
  setup["policy"] = policy;
  return setup;
}

// The ping loop's options, taken from the command line; the same for every pairing.
bench::PingOptions MakePingOptions(const Options& o) {
  bench::PingOptions po;
  po.cycles = o.cycles;
  po.warmup = o.warmup;
  po.period_ns = static_cast<std::int64_t>(o.period_ms * 1e6);
  po.budget_ns = static_cast<std::int64_t>(o.budget_ms * 1e6);
  po.bicycle_id = o.bicycle_id;
  po.discovery_timeout_s = o.discovery_timeout_s;
  return po;
}

// What the ping-pong and loop runs gather for the report: the measured runs and, for the
// pairings that failed to run, why.
struct Runs {
  std::vector<bench::Measurement> measured;
  ordered_json failed = ordered_json::array();
};

// The command line of a spawned pong for the pong side's vendor, alive long enough for
// discovery and every cycle (it also dies with this process).
std::vector<std::string> PongArgv(const Options& o, const std::string& self, bus::Middleware pong) {
  std::vector<std::string> argv = {self, "--role", "pong", "--die-with-parent", "--duration",
                                   std::to_string(o.discovery_timeout_s + 60 +
                                                  (o.cycles + o.warmup) * o.period_ms / 1e3)};
  for (auto& a : BusArgs(o.bus, pong)) argv.push_back(a);
  return argv;
}

bench::BaselineOptions MakeBaselineOptions(const Options& o, std::int64_t period_ns) {
  bench::BaselineOptions bo;
  bo.domain_id = o.bus.domain_id;
  bo.period_ns = period_ns;
  bo.seconds = o.baseline_seconds > 0
                   ? o.baseline_seconds
                   : std::clamp(o.cycles * o.period_ms / 1e3, 3.0, 10.0);
  bo.rt_priority = o.rt_priority;
  bo.mlock = o.mlock;
  return bo;
}

// The raw-API ping-pong of one pairing, the floor its run's ratios are taken against. It
// runs right after that pairing's ping-pong, not after all of them: on this shared VM the
// round trip drifts by 20-30 % over minutes, and a floor measured a few minutes later read
// as a bus overhead (or gain) of that size. The stall witness still runs, as it did for the
// ping-pong: the same conditions for both.
void RunRawFloor(const Options& o, const Pairing& pr, std::int64_t period_ns,
                 bench::Baselines* baselines) {
  if (!o.baselines || process::ShutdownRequested()) return;
  baselines->ran = true;
  const bench::BaselineOptions bo = MakeBaselineOptions(o, period_ns);
  if (!o.quiet) {
    std::fprintf(stderr, "[baseline] raw-API ping-pong %s for %.0f s...\n", pr.Name().c_str(),
                 bo.seconds);
  }
  baselines->raw[pr.Name()] =
      bench::RunRawPingPong(bo, process::ExecutableDir(), std::string(bus::ToString(pr.ping)),
                            std::string(bus::ToString(pr.pong)));
}

// The state/command ping-pong on each pairing, a pong spawned per pairing unless it is
// external, each followed by its raw-API floor. A pairing that fails is reported and the next
// one still runs.
void RunPingPongs(const Options& o, const std::vector<Pairing>& pairings,
                  const bench::PingOptions& po, Runs* runs, bench::Baselines* baselines) {
  const std::string self = o.pong == "spawn" ? SelfPath() : "";
  for (const auto& pr : pairings) {
    if (process::ShutdownRequested()) break;
    std::optional<process::ChildProcess> pong;
    try {
      if (o.pong == "spawn") {
        // The pong's policy follows the ping's (best effort: it falls back like the ping).
        pong.emplace(PongArgv(o, self, pr.pong));
      }
      bus::BusOptions b = o.bus;
      b.middleware = pr.ping;
      auto participant = bus::CreateParticipant(b);
      bench::Progress progress;
      bench::Measurement m;
      {
        ProgressLine line(pr.Name(), progress, o.quiet);
        m = bench::RunPing(*participant, po, &progress);
      }
      m.pairing = pr.Name();
      m.pong_middleware = std::string(bus::ToString(pr.pong));
      runs->measured.push_back(std::move(m));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "riderless-bench: %s: %s\n", pr.Name().c_str(), e.what());
      if (pong && !pong->Running()) std::fprintf(stderr, "%s\n", pong->Describe().c_str());
      runs->failed.push_back({{"pairing", pr.Name()}, {"error", e.what()}});
    }
    if (pong) pong->Stop(SIGTERM, 5s);
    RunRawFloor(o, pr, po.period_ns, baselines);
  }
}

// The whole loop per pairing (plant on the ping's vendor, controller on the pong's):
// lockstep as fast as it goes, then real time at 10 ms.
void RunWholeLoops(const Options& o, const std::vector<Pairing>& pairings, Runs* runs) {
  bench::LoopOptions lo;
  lo.bin_dir = process::ExecutableDir();
  lo.bus = o.bus;
  lo.cycles = o.cycles;
  lo.warmup = o.warmup;
  lo.rt = o.rt_priority > 0;
  for (const auto& pr : pairings) {
    for (const bool lockstep : {true, false}) {
      if (process::ShutdownRequested()) break;
      lo.lockstep = lockstep;
      const std::string name =
          std::string(lockstep ? "loop-lockstep " : "loop-realtime ") + pr.Name();
      if (!o.quiet) std::fprintf(stderr, "[%s] %d periods of the real plant and controller...\n",
                                 name.c_str(), o.cycles);
      try {
        runs->measured.push_back(bench::RunLoop(lo, pr.ping, pr.pong));
      } catch (const std::exception& e) {
        std::fprintf(stderr, "riderless-bench: %s: %s\n", name.c_str(), e.what());
        runs->failed.push_back({{"pairing", name}, {"error", e.what()}});
      }
    }
  }
}

// Counts each run's misses that fell in a machine stall, which tells the machine's misses
// from the services'.
void CountMissesInStalls(const std::vector<process::Stall>& stalls,
                         std::vector<bench::Measurement>* runs) {
  for (auto& m : *runs) {
    std::vector<process::MissedPeriod> misses;
    for (const std::int64_t start : bench::MissedPeriodStarts(m)) misses.push_back({start, ""});
    m.misses_in_machine_stall = static_cast<std::int64_t>(
        process::ExplainMisses(misses, stalls, m.period_ns).explained.size());
  }
}

// cyclictest and ddsperf, run now on this machine: the floors of the kernel and of
// Cyclone's own tool.
void RunMachineFloors(const Options& o, std::int64_t period_ns, bench::Baselines* baselines) {
  if (!o.baselines || process::ShutdownRequested()) return;
  baselines->ran = true;
  const bench::BaselineOptions bo = MakeBaselineOptions(o, period_ns);
  if (!o.quiet) std::fprintf(stderr, "[baseline] cyclictest for %.0f s...\n", bo.seconds);
  baselines->cyclictest = bench::RunCyclictest(bo);
  if (!o.quiet) std::fprintf(stderr, "[baseline] ddsperf ping-pong for %.0f s...\n", bo.seconds);
  baselines->ddsperf = bench::RunDdsperf(bo);
}

// Writes the CSV and the plot if asked, and returns the report's "outputs" object naming the
// files written, so the report says where its figures went.
ordered_json WriteOutputs(const Options& o, const std::vector<bench::Measurement>& runs,
                          const ordered_json& report) {
  ordered_json outputs;
  if (!o.csv.empty()) {
    bench::WriteCsv(o.csv, runs);
    outputs["csv"] = o.csv;
  }
  if (!o.plot.empty()) {
    const std::string err = bench::WritePlot(o.plot, runs, report);
    outputs["plot"] = err.empty() ? ordered_json(o.plot) : ordered_json(nullptr);
    if (!err.empty()) {
      outputs["plot_error"] = err;
      std::fprintf(stderr, "riderless-bench: no plot: %s\n", err.c_str());
    }
  }
  if (!o.out.empty()) outputs["json"] = o.out;
  return outputs;
}

// Hands the finished report to each place asked for: the --out file, the table on stderr,
// the JSON line on stdout.
void EmitReport(const Options& o, const ordered_json& report) {
  if (!o.out.empty()) {
    std::ofstream f(o.out);
    f << report.dump(2) << "\n";
    if (!f) throw std::runtime_error("--out " + o.out + ": cannot write the file");
  }
  if (!o.quiet) PrintHuman(report);
  if (o.json) std::cout << report.dump() << std::endl;
}

int RunPingRole(const Options& o) {
  const std::vector<Pairing> pairings = ChoosePairings(o);
  process::InstallShutdownHandlers();
  ordered_json setup = SetUpMeasuringThread(o);
  const bench::PingOptions po = MakePingOptions(o);

  // The machine's own stalls, seen from outside the loop: each miss is then either in a
  // period where a CPU stood still for half of it, or the services'.
  std::optional<process::StallWitness> witness;
  if (o.stall_witness) witness.emplace();
  setup["stall_witness"] = !witness ? "off" : witness->realtime() ? "SCHED_FIFO 90, every CPU"
                                                                 : "not real-time (not permitted)";

  Runs runs;
  bench::Baselines baselines;
  RunPingPongs(o, pairings, po, &runs, &baselines);
  if (o.loop) RunWholeLoops(o, pairings, &runs);
  if (witness) CountMissesInStalls(witness->Stop(), &runs.measured);
  RunMachineFloors(o, po.period_ns, &baselines);

  ordered_json report = bench::MakeReport(runs.measured, baselines, setup);
  if (!runs.failed.empty()) report["failed"] = runs.failed;
  const ordered_json outputs = WriteOutputs(o, runs.measured, report);
  report["outputs"] = outputs;
  EmitReport(o, report);
  return runs.failed.empty() && !runs.measured.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return process::RunMain("riderless-bench", [&] {
    CLI::App app{
        "riderless-bench: state/command ping-pong at a fixed period on each middleware and "
        "pairing, timed on the pinging side's clock: state-to-command latency, the loop's "
        "period error (jitter) and deadline misses, with Cyclone's ddsperf and cyclictest run "
        "on the same machine as the floor. See bench/README.md.",
        "riderless-bench"};
    app.footer("Exit status: 0 every pairing ran; 1 a pairing failed to run (said on stderr); 2 usage. "
               "Deadline misses are reported, not failures.");
    Options o;
    bus::AddBusOptions(app, o.bus, "bench");
    app.add_option("--role", o.role, "ping (measure; the default) | pong (answer; spawned by ping)")
        ->check(CLI::IsMember({"ping", "pong"}))
        ->capture_default_str();
    app.add_option("--cycles", o.cycles, "measured cycles per pairing")
        ->check(CLI::Range(1, 10'000'000))
        ->capture_default_str();
    app.add_option("--warmup", o.warmup, "cycles run first and not measured")
        ->check(CLI::Range(0, 1'000'000))
        ->capture_default_str();
    app.add_option("--period-ms", o.period_ms, "loop period")
        ->check(CLI::Range(0.05, 10000.0))
        ->capture_default_str();
    app.add_option("--budget-ms", o.budget_ms,
                   "an answer later than this after its state is a deadline miss (default: the period)")
        ->check(CLI::NonNegativeNumber);
    auto* pairing = app.add_option("--pairing", o.pairing,
                                   "PING:PONG vendors, e.g. fastdds:cyclonedds (default: "
                                   "--middleware on both sides)");
    app.add_flag("--all-pairings", o.all_pairings,
                 "fastdds:fastdds, cyclonedds:cyclonedds, fastdds:cyclonedds, cyclonedds:fastdds")
        ->excludes(pairing);
    app.add_option("--pong", o.pong,
                   "spawn: start the pong here (the default); external: one runs already (e.g. "
                   "on another host: riderless-bench --role pong ...)")
        ->check(CLI::IsMember({"spawn", "external"}))
        ->capture_default_str();
    app.add_option("--bicycle-id", o.bicycle_id, "bicycle id the ping-pong uses on the domain")
        ->capture_default_str();
    app.add_flag("--json", o.json, "print the report as one JSON object on stdout");
    app.add_option("--out", o.out, "write the report (JSON, indented) to this file");
    app.add_option("--csv", o.csv, "write one line per cycle to this CSV file");
    app.add_option("--plot", o.plot,
                   "draw the distributions (gnuplot): FILE.png, FILE.svg, or FILE.html (SVG "
                   "inline with a table)");
    app.add_flag("!--no-baselines", o.baselines, "skip ddsperf and cyclictest");
    app.add_option("--baseline-seconds", o.baseline_seconds,
                   "run time of each baseline (default: the run's length, clamped to 3..10 s)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--rt-priority", o.rt_priority,
                   "SCHED_FIFO priority for the ping loop and cyclictest (0: SCHED_OTHER)")
        ->check(CLI::Range(0, 99))
        ->capture_default_str();
    app.add_flag("!--no-mlock", o.mlock, "do not mlockall (the bench and cyclictest -m)");
    app.add_flag("!--no-stall-witness", o.stall_witness,
                 "do not watch for machine stalls (a thread per CPU at SCHED_FIFO 90 waking "
                 "every 1 ms, which tells the machine's misses from the services')");
    app.add_option("--discovery-timeout", o.discovery_timeout_s, "seconds to wait for the pong")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_flag("--quiet", o.quiet, "no progress line and no table on stderr");
    app.add_flag("--loop", o.loop,
                 "also run the whole loop per pairing: the real riderless-plant (paper-controlled) "
                 "against the real riderless-controller, lockstep and real time at 10 ms, "
                 "--cycles periods each, with the latency's legs per period");
    app.add_option("--duration", o.duration_s, "pong: stop after this many seconds (0: on SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    app.add_flag("--die-with-parent", o.die_with_parent, "pong: exit when the spawning ping exits")
        ->group("");
    process::ParseOrExit(app, argc, argv);
    if (o.role == "pong") return RunPongRole(o);
    return RunPingRole(o);
  });
}
