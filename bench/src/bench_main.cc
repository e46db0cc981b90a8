// riderless-bench: latency and jitter measurement runs of a state/command ping-pong on each
// middleware and pairing, with ddsperf and cyclictest as the floor, measured in the same run.
// See bench/README.md.

#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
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
#include "fleet_alias.h"
#include "report_table.h"
#include "security_ratio.h"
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
  int rounds = 1;
  bool compare_plain = false;  // each secure ping-pong beside a plain one (security_ratio_*)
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
bench::BaselineResult RunRawFloor(const Options& o, const Pairing& pr,
                                  const bench::BaselineOptions& bo) {
  if (!o.quiet) {
    std::fprintf(stderr, "[baseline] raw-API ping-pong %s for %.1f s...\n", pr.Name().c_str(),
                 bo.seconds);
  }
  return bench::RunRawPingPong(bo, bench::RawFloorDir(), std::string(bus::ToString(pr.ping)),
                               std::string(bus::ToString(pr.pong)));
}

bool IsCycloneOnly(const Pairing& pr) {
  return pr.ping == bus::Middleware::kCycloneDds && pr.pong == bus::Middleware::kCycloneDds;
}

// One pairing's ping-pong over one round: a pong spawned unless external. Throws what
// stopped it.
bench::Measurement RunOnePingPong(const Options& o, const Pairing& pr, const bench::PingOptions& po,
                                  const std::string& self, const std::string& label) {
  std::optional<process::ChildProcess> pong;
  // The pong's policy follows the ping's (best effort: it falls back like the ping).
  const auto env = o.bus.security.directory.empty() ? bench::PlainRunEnvironment() : bench::Env{};
  if (o.pong == "spawn") pong.emplace(PongArgv(o, self, pr.pong), env);
  try {
    bus::BusOptions b = o.bus;
    b.middleware = pr.ping;
    auto participant = bus::CreateParticipant(b);
    bench::Progress progress;
    bench::Measurement m;
    {
      ProgressLine line(label, progress, o.quiet);
      m = bench::RunPing(*participant, po, &progress);
    }
    m.pairing = pr.Name();
    m.pong_middleware = std::string(bus::ToString(pr.pong));
    if (pong) pong->Stop(SIGTERM, 5s);
    return m;
  } catch (const std::exception& e) {
    std::string what = e.what();
    if (pong && !pong->Running()) what += "\n" + pong->Describe();
    if (pong) pong->Stop(SIGTERM, 5s);
    throw std::runtime_error(what);
  }
}

// What the rounds of one pairing gather: its ping-pong pooled, its floors per round.
struct PairingRounds {
  std::optional<bench::Measurement> pooled, plain;
  std::vector<bench::BaselineResult> raw, ddsperf;
  ordered_json per_round = ordered_json::array();
  bool failed = false;
};

// The state/command ping-pong on each pairing, each followed by its raw-API floor (and on
// Cyclone↔Cyclone by ddsperf, the floor of that pairing). With --rounds K the pairings take
// turns K times, --cycles/K each: the ping-pong and its floors then see the same minutes of
// the machine, and the report pools the rounds (each round's p50 ratio in "rounds"). A
// pairing that fails is reported and not run again; the others still run.
void RunPingPongs(const Options& o, const std::vector<Pairing>& pairings,
                  const bench::PingOptions& po, Runs* runs, bench::Baselines* baselines) {
  const std::string self = o.pong == "spawn" ? SelfPath() : "";
  std::vector<PairingRounds> acc(pairings.size());
  bench::BaselineOptions bo = MakeBaselineOptions(o, po.period_ns);
  bo.seconds = std::max(1.0, bo.seconds / o.rounds);
  for (int round = 0; round < o.rounds; ++round) {
    for (std::size_t i = 0; i < pairings.size(); ++i) {
      const Pairing& pr = pairings[i];
      PairingRounds& a = acc[i];
      if (process::ShutdownRequested() || a.failed) continue;
      bench::PingOptions rpo = po;
      rpo.cycles = po.cycles / o.rounds + (round < po.cycles % o.rounds ? 1 : 0);
      const std::string label =
          o.rounds > 1 ? pr.Name() + " round " + std::to_string(round + 1) : pr.Name();
      try {
        if (o.compare_plain) {  // just before; next domain: Cyclone refuses plain in a secure one
          Options plain = o;
          plain.bus.security = {};
          plain.bus.domain_id += o.bus.domain_id < bus::kMaxDomainId ? 1 : -1;
          bench::Measurement p = RunOnePingPong(plain, pr, rpo, self, label + " plain");
          if (a.plain) bench::AppendRound(&*a.plain, std::move(p));
          if (!a.plain) a.plain = std::move(p);
        }
        bench::Measurement m = RunOnePingPong(o, pr, rpo, self, label);
        ordered_json one = {{"round", round + 1},
                            {"latency_p50_us", bench::Figures::Of(m).latency_us.Percentile(0.5)}};
        if (!a.pooled) {
          a.pooled = std::move(m);
        } else {
          bench::AppendRound(&*a.pooled, std::move(m));
        }
        a.per_round.push_back(one);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "riderless-bench: %s: %s\n", label.c_str(), e.what());
        runs->failed.push_back({{"pairing", pr.Name()}, {"error", e.what()}});
        a.failed = true;
      }
      if (!o.baselines || process::ShutdownRequested()) continue;
      a.raw.push_back(RunRawFloor(o, pr, bo));
      if (!a.failed && a.raw.back().figures) {
        ordered_json& one = a.per_round.back();
        one["raw_rtt_p50_us"] = a.raw.back().figures->p50;
        one["latency_p50_to_raw_rtt_p50"] = one["latency_p50_us"].get<double>() / a.raw.back().figures->p50;
      }
      if (IsCycloneOnly(pr)) {
        if (!o.quiet) std::fprintf(stderr, "[baseline] ddsperf ping-pong for %.1f s...\n", bo.seconds);
        a.ddsperf.push_back(bench::RunDdsperf(bo));
      }
    }
  }
  for (std::size_t i = 0; i < pairings.size(); ++i) {
    PairingRounds& a = acc[i];
    if (a.pooled) {
      if (o.rounds > 1) a.pooled->extra["rounds"] = a.per_round;
      if (a.plain) bench::AddSecurityRatios(*a.plain, &*a.pooled);
      runs->measured.push_back(std::move(*a.pooled));
    }
    if (!a.raw.empty()) {
      baselines->ran = true;
      baselines->raw[pairings[i].Name()] = bench::PoolRounds(a.raw);
    }
    if (!a.ddsperf.empty()) baselines->ddsperf = bench::PoolRounds(a.ddsperf);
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
// Cyclone's own tool (ddsperf only when no Cyclone↔Cyclone pairing ran: it ran beside that).
void RunMachineFloors(const Options& o, const std::vector<Pairing>& pairings,
                      std::int64_t period_ns, bench::Baselines* baselines) {
  if (!o.baselines || process::ShutdownRequested()) return;
  baselines->ran = true;
  const bench::BaselineOptions bo = MakeBaselineOptions(o, period_ns);
  if (!o.quiet) std::fprintf(stderr, "[baseline] cyclictest for %.0f s...\n", bo.seconds);
  baselines->cyclictest = bench::RunCyclictest(bo);
  if (std::any_of(pairings.begin(), pairings.end(), IsCycloneOnly)) return;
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
  if (!o.quiet) bench::PrintReportTable(report);
  if (o.json) std::cout << report.dump() << std::endl;
}

int RunPingRole(const Options& o) {
  if (o.compare_plain && (o.bus.security.directory.empty() || o.pong != "spawn")) {
    throw std::invalid_argument("--compare-plain: needs --security DIR (or RIDERLESS_SECURITY) "
                                "and a spawned pong (its plain runs are on --domain + 1)");
  }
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
  RunMachineFloors(o, pairings, po.period_ns, &baselines);

  ordered_json report = bench::MakeReport(runs.measured, baselines, setup);
  if (!runs.failed.empty()) report["failed"] = runs.failed;
  const ordered_json outputs = WriteOutputs(o, runs.measured, report);
  report["outputs"] = outputs;
  EmitReport(o, report);
  return runs.failed.empty() && !runs.measured.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (const int rc = bench::ExecFleetBenchIfAsked(argc, argv); rc != 0) return rc;
  return process::RunMain("riderless-bench", [&] {
    CLI::App app{
        "riderless-bench: state/command ping-pong at a fixed period on each middleware and "
        "pairing, timed on the pinging side's clock: state-to-command latency, the loop's "
        "period error (jitter) and deadline misses, with Cyclone's ddsperf and cyclictest run "
        "on the same machine as the floor. See bench/README.md.",
        "riderless-bench"};
    app.footer("Exit status: 0 every pairing ran; 1 a pairing failed to run (said on stderr); 2 usage. "
               "Deadline misses are reported, not failures. --fleet N1,N2,...: riderless-bench-fleet.");
    Options o;
    bus::AddBusOptions(app, o.bus, "bench");
    app.add_option("--role", o.role, "ping (measure; the default) | pong (answer; spawned by ping)")
        ->check(CLI::IsMember({"ping", "pong"}))
        ->capture_default_str();
    app.add_option("--cycles", o.cycles, "measured cycles per pairing")
        ->check(CLI::Range(1, 10'000'000))
        ->capture_default_str();
    app.add_option("--rounds", o.rounds,
                   "pairings take turns this many times, --cycles/ROUNDS each, each round "
                   "followed by its floors; the report pools the rounds")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    app.add_flag("--compare-plain", o.compare_plain,
                 "with --security: before each secure ping-pong run the same one plain (on "
                 "--domain + 1); each run then has security_ratio_p50 and security_ratio_p99 "
                 "(secure over plain)");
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
