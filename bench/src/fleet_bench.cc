#include "fleet_bench.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "riderless/bus/fleet_layout.h"
#include "riderless/bus/options.h"
#include "riderless/process/child_process.h"

namespace riderless::bench {
namespace {

using process::ChildProcess;
using namespace std::chrono_literals;
using Json = nlohmann::ordered_json;

// A process's CPU time so far, s: the sum over its threads of the time on a CPU the scheduler
// counts in ns (/proc/PID/task/*/schedstat), not the 10 ms ticks of /proc/PID/stat, which a
// controller's 1 % of a second would show as 0 or 1. Threads that ended are not in it, which
// a sampling window in the middle of a run does not see.
double CpuSeconds(pid_t pid) {
  double ns = 0;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    std::ifstream f(task.path() / "schedstat");
    double on_cpu = 0;
    if (f >> on_cpu) ns += on_cpu;
  }
  return ns * 1e-9;
}

// A process's resident memory, kB (0 once it is gone).
double ResidentKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(f, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  }
  return 0.0;
}

Json MeanMax(const std::vector<double>& xs) {
  double sum = 0, max = 0;
  for (double x : xs) sum += x, max = std::max(max, x);
  return {{"mean", xs.empty() ? 0.0 : sum / xs.size()}, {"max", max}};
}

double Median(std::vector<double> xs) {
  if (xs.empty()) return 0.0;
  std::sort(xs.begin(), xs.end());
  return xs.size() % 2 ? xs[xs.size() / 2] : 0.5 * (xs[xs.size() / 2 - 1] + xs[xs.size() / 2]);
}

// As `riderless run --bicycles` starts them: each in its bicycle's partition, at its fleet
// participant index, discovering its bicycle's other service only (bus/fleet_layout.h).
std::vector<std::string> Common(const FleetBenchOptions& o, int n, int id, bus::FleetRole role) {
  const bus::FleetLayout layout{.bicycles = n};
  std::vector<std::string> args = {"--middleware", o.middleware, "--domain", std::to_string(o.domain),
                                   "--partitions", o.partitions, "--bicycle-id", std::to_string(id),
                                   "--json"};
  if (o.fleet_discovery) {
    const auto discovery = bus::FleetDiscoveryArgs(layout, role, id);
    args.insert(args.end(), discovery.begin(), discovery.end());
  } else {
    args.insert(args.end(), {"--max-participants", std::to_string(bus::FleetMaxParticipantIndex(layout))});
  }
  return args;
}

std::vector<std::string> PlantArgs(const FleetBenchOptions& o, int n, int id) {
  std::vector<std::string> args = {"--scenario", "paper-controlled", "--duration", std::to_string(o.duration_s)};
  if (o.spread_phases) args.insert(args.end(), {"--phase-ms", std::to_string(bus::FleetPhaseMs({.bicycles = n}, id))});
  return args;
}

std::unique_ptr<ChildProcess> Start(const FleetBenchOptions& o, const std::string& program, int n,
                                    int id, std::vector<std::string> extra) {
  std::vector<std::string> argv{o.bin_dir + "/" + program};
  const auto role = program == "riderless-plant" ? bus::FleetRole::kPlant : bus::FleetRole::kController;
  const auto common = Common(o, n, id, role);
  argv.insert(argv.end(), common.begin(), common.end());
  argv.insert(argv.end(), extra.begin(), extra.end());
  return std::make_unique<ChildProcess>(argv);
}

Json RunOne(const FleetBenchOptions& o, int n) {
  std::vector<std::unique_ptr<ChildProcess>> controllers, plants;
  for (int id = 1; id <= n; ++id) controllers.push_back(Start(o, "riderless-controller", n, id, {}));
  std::this_thread::sleep_for(1s);  // not synchronisation: the controllers' own start-up, not timed
  const auto started = std::chrono::steady_clock::now();
  for (int id = 1; id <= n; ++id) {
    plants.push_back(Start(o, "riderless-plant", n, id,
                           PlantArgs(o, n, id)));
  }
  // Discovery: until every plant's controller has answered (the plant says so on stderr).
  double discovery_s = -1;
  while (std::chrono::steady_clock::now() - started < 60s) {
    const bool all = std::all_of(plants.begin(), plants.end(), [](const auto& p) {
      return p->Stderr().find("answered; starting the run") != std::string::npos;
    });
    if (all) {
      discovery_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      break;
    }
    std::this_thread::sleep_for(5ms);
  }
  // The middle of the run: from 2 s in to 2 s before its end.
  const auto window = std::chrono::milliseconds(static_cast<int>(std::max(1.0, o.duration_s - 4.0) * 1000));
  std::this_thread::sleep_for(2s);  // not synchronisation: the start of the run left out
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<double> cpu0;
  for (const auto* group : {&controllers, &plants}) {
    for (const auto& p : *group) cpu0.push_back(CpuSeconds(p->pid()));
  }
  std::this_thread::sleep_for(window);  // not synchronisation: the sampling window itself
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> cpu_c, cpu_p, rss_c, rss_p;
  std::size_t k = 0;
  for (const auto& p : controllers) {
    cpu_c.push_back(100.0 * (CpuSeconds(p->pid()) - cpu0[k++]) / wall);
    rss_c.push_back(ResidentKb(p->pid()));
  }
  for (const auto& p : plants) {
    cpu_p.push_back(100.0 * (CpuSeconds(p->pid()) - cpu0[k++]) / wall);
    rss_p.push_back(ResidentKb(p->pid()));
  }
  std::vector<double> p50, p99;
  int missing_worst = 0, fallen = 0;
  for (auto& p : plants) {
    if (p->Wait(std::chrono::milliseconds(static_cast<int>(o.duration_s * 1000) + 30000)) != 0) {
      throw std::runtime_error("a plant of " + std::to_string(n) + " failed:\n" + p->Describe());
    }
    const auto lines = p->StdoutLines();
    if (lines.empty()) throw std::runtime_error("a plant left no summary:\n" + p->Describe());
    const auto j = nlohmann::json::parse(lines.back());
    p50.push_back(j["latency_us"]["p50"].get<double>());
    p99.push_back(j["latency_us"]["p99"].get<double>());
    missing_worst = std::max(missing_worst, j["missing_commands"].get<int>());
    fallen += j["fallen"].get<bool>();
  }
  for (auto& p : controllers) p->Stop(SIGINT, 5s);
  return {{"bicycles", n},
          {"cpu_pct", {{"controller", MeanMax(cpu_c)}, {"plant", MeanMax(cpu_p)}}},
          {"rss_kb", {{"controller", MeanMax(rss_c)}, {"plant", MeanMax(rss_p)}}},
          {"discovery_s", discovery_s},
          {"latency_us",
           {{"p50_median", Median(p50)}, {"p99_median", Median(p99)},
            {"p99_worst", *std::max_element(p99.begin(), p99.end())}}},
          {"missing_worst", missing_worst},
          {"fallen", fallen}};
}

}  // namespace

Json RunFleetBench(const FleetBenchOptions& o) {
  Json runs = Json::array();
  for (const int n : o.bicycles) {
    Json run = RunOne(o, n);
    if (!runs.empty()) {
      const Json& first = runs.front();
      run["ratio_to_first"] = {
          {"cpu_controller", run["cpu_pct"]["controller"]["mean"].get<double>() /
                                 first["cpu_pct"]["controller"]["mean"].get<double>()},
          {"p99_median", run["latency_us"]["p99_median"].get<double>() /
                             first["latency_us"]["p99_median"].get<double>()}};
    }
    runs.push_back(std::move(run));
  }
  return {{"options",
           {{"bicycles", o.bicycles}, {"duration_s", o.duration_s}, {"middleware", o.middleware},
            {"partitions", o.partitions}, {"discovery", o.fleet_discovery ? "fleet" : "all"},
            {"phases", o.spread_phases ? "spread" : "free"}, {"domain", o.domain}}},
          {"runs", std::move(runs)}};
}

std::string FormatFleetBench(const Json& r) {
  std::ostringstream os;
  const auto& o = r["options"];
  os << "fleet on one host, " << o["middleware"].get<std::string>() << ", partitions "
     << o["partitions"].get<std::string>() << ", discovery " << o["discovery"].get<std::string>()
     << ", phases " << o["phases"].get<std::string>() << ", the paper's controlled run for "
     << o["duration_s"].get<double>() << " s in real time\n";
  os << "   N  CPU/controller  CPU/plant  RSS/controller  discovery  latency p50   p99 median/worst  missing  x first (CPU, p99)\n";
  char line[256];
  for (const auto& run : r["runs"]) {
    const auto& l = run["latency_us"];
    std::snprintf(line, sizeof line, "%4d  %12.2f %%  %7.2f %%  %11.1f MB  %7.2f s  %8.0f us  %7.0f / %5.0f us  %7d",
                  run["bicycles"].get<int>(), run["cpu_pct"]["controller"]["mean"].get<double>(),
                  run["cpu_pct"]["plant"]["mean"].get<double>(),
                  run["rss_kb"]["controller"]["mean"].get<double>() / 1024.0,
                  run["discovery_s"].get<double>(), l["p50_median"].get<double>(),
                  l["p99_median"].get<double>(), l["p99_worst"].get<double>(),
                  run["missing_worst"].get<int>());
    os << line;
    if (run.contains("ratio_to_first")) {
      std::snprintf(line, sizeof line, "  %.2f, %.2f", run["ratio_to_first"]["cpu_controller"].get<double>(),
                    run["ratio_to_first"]["p99_median"].get<double>());
      os << line;
    }
    if (run["fallen"].get<int>() > 0) os << "  (" << run["fallen"].get<int>() << " FELL)";
    os << "\n";
  }
  return os.str();
}

}  // namespace riderless::bench
