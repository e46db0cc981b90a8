#include "fleet_bench.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "riderless/bus/fleet_layout.h"
#include "riderless/bus/options.h"
#include "netns_hosts.h"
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

// Over the bicycles, and bicycle 1's apart (the one --cpus first-alone keeps on its own CPU).
Json MeanMax(const std::vector<double>& xs) {
  double sum = 0, max = 0;
  for (double x : xs) sum += x, max = std::max(max, x);
  return {{"mean", xs.empty() ? 0.0 : sum / xs.size()}, {"max", max}, {"bicycle_1", xs.empty() ? 0.0 : xs[0]}};
}

double Median(std::vector<double> xs) {
  if (xs.empty()) return 0.0;
  std::sort(xs.begin(), xs.end());
  return xs.size() % 2 ? xs[xs.size() / 2] : 0.5 * (xs[xs.size() / 2 - 1] + xs[xs.size() / 2]);
}

// Where one run's processes are: the domain sharing and, with --hosts, the namespaces.
struct Placement {
  bool own_domains = false;
  const NetnsHosts* hosts = nullptr;  ///< nullptr: this host, loopback
};

// Bicycle `id`'s plant on host (id-1) mod H, its controller on the next: every state and
// command crosses the switch.
int HostOf(const Placement& at, bus::FleetRole role, int id) {
  if (!at.hosts) return 0;
  return (id - 1 + (role == bus::FleetRole::kPlant ? 0 : 1)) % at.hosts->count();
}

// As `riderless run --bicycles` starts them: each in its bicycle's partition, at its fleet
// participant index, discovering its bicycle's other service only (bus/fleet_layout.h). On
// own domains a bicycle is a fleet of one on its domain.
std::vector<std::string> Common(const FleetBenchOptions& o, const Placement& at, int n, int id,
                                bus::FleetRole role) {
  const bus::FleetLayout layout{.bicycles = at.own_domains ? 1 : n};
  const int layout_id = at.own_domains ? 1 : id;
  const int domain = o.domain + (at.own_domains ? id - 1 : 0);
  std::vector<std::string> args = {"--middleware", o.middleware, "--domain", std::to_string(domain),
                                   "--partitions", o.partitions, "--bicycle-id", std::to_string(id),
                                   "--json"};
  if (o.fleet_discovery) {
    const auto discovery = bus::FleetDiscoveryArgs(layout, role, layout_id);
    args.insert(args.end(), discovery.begin(), discovery.end());
  } else {
    args.insert(args.end(), {"--max-participants", std::to_string(bus::FleetMaxParticipantIndex(layout))});
  }
  if (at.hosts) {
    args.insert(args.end(), {"--interface", at.hosts->Address(HostOf(at, role, id)), "--peers",
                             at.hosts->Addresses()});
  }
  return args;
}

std::vector<std::string> PlantArgs(const FleetBenchOptions& o, int n, int id) {
  std::vector<std::string> args = {"--scenario", "paper-controlled", "--duration", std::to_string(o.duration_s)};
  if (o.spread_phases) args.insert(args.end(), {"--phase-ms", std::to_string(bus::FleetPhaseMs({.bicycles = n}, id))});
  return args;
}

std::unique_ptr<ChildProcess> Start(const FleetBenchOptions& o, const Placement& at,
                                    const std::string& program, int n, int id,
                                    std::vector<std::string> extra) {
  std::vector<std::string> argv{o.bin_dir + "/" + program};
  const auto role = program == "riderless-plant" ? bus::FleetRole::kPlant : bus::FleetRole::kController;
  const auto common = Common(o, at, n, id, role);
  argv.insert(argv.end(), common.begin(), common.end());
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (o.rt) argv.push_back("--rt");
  if (at.hosts) {
    argv = at.hosts->In(HostOf(at, role, id), std::move(argv));
  }
  return std::make_unique<ChildProcess>(argv, std::map<std::string, std::string>{},
                                        ChildProcess::Stderr::kCapture,
                                        process::CpusOfBicycle(o.cpus, id));
}

Json RunOne(const FleetBenchOptions& o, const Placement& at, int n) {
  std::vector<std::unique_ptr<ChildProcess>> controllers, plants;
  for (int id = 1; id <= n; ++id) controllers.push_back(Start(o, at, "riderless-controller", n, id, {}));
  std::this_thread::sleep_for(1s);  // not synchronisation: the controllers' own start-up, not timed
  const auto started = std::chrono::steady_clock::now();
  for (int id = 1; id <= n; ++id) {
    plants.push_back(Start(o, at, "riderless-plant", n, id, PlantArgs(o, n, id)));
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
  const NetnsHosts::Traffic link0 = at.hosts ? at.hosts->Switched() : NetnsHosts::Traffic{};
  std::this_thread::sleep_for(window);  // not synchronisation: the sampling window itself
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const NetnsHosts::Traffic link1 = at.hosts ? at.hosts->Switched() : NetnsHosts::Traffic{};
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
  Json plant_cpus = Json::array();  // where each plant says it ran: the placement as it was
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
    plant_cpus.push_back(Json(j["rt"].value("cpus_allowed", nlohmann::json::array())));
    fallen += j["fallen"].get<bool>();
  }
  for (auto& p : controllers) p->Stop(SIGINT, 5s);
  Json result = {{"bicycles", n},
          {"domains", at.own_domains ? "own" : "shared"},
          {"cpu_pct", {{"controller", MeanMax(cpu_c)}, {"plant", MeanMax(cpu_p)}}},
          {"rss_kb", {{"controller", MeanMax(rss_c)}, {"plant", MeanMax(rss_p)}}},
          {"discovery_s", discovery_s},
          {"latency_us",
           {{"p50_median", Median(p50)}, {"p99_median", Median(p99)},
            {"p99_worst", *std::max_element(p99.begin(), p99.end())}, {"p99_bicycle_1", p99[0]}}},
          {"missing_worst", missing_worst},
          {"fallen", fallen},
          {"plant_cpus", std::move(plant_cpus)}};
  if (at.hosts) {
    // Between hosts: each bicycle's states and commands, their acknowledgements and discovery.
    const double bytes_per_s = (link1.bytes - link0.bytes) / wall;
    result["link"] = {{"bytes_per_s", bytes_per_s},
                      {"packets_per_s", (link1.packets - link0.packets) / wall},
                      {"bytes_per_s_per_bicycle", bytes_per_s / n}};
  }
  return result;
}

// `run`'s figures over `to`'s; 0 where `to` has none (a window that saw no CPU time), so
// that the JSON holds a number and the table can print it.
Json Ratios(const Json& run, const Json& to) {
  const auto ratio = [&](const char* pointer) {
    const Json::json_pointer at(pointer);
    const double d = to.at(at).get<double>();
    return d > 0 ? run.at(at).get<double>() / d : 0.0;
  };
  return {{"cpu_controller", ratio("/cpu_pct/controller/mean")},
          {"cpu_controller_bicycle_1", ratio("/cpu_pct/controller/bicycle_1")},
          {"p99_median", ratio("/latency_us/p99_median")},
          {"p99_bicycle_1", ratio("/latency_us/p99_bicycle_1")}};
}

}  // namespace

Json RunFleetBench(const FleetBenchOptions& o) {
  std::unique_ptr<NetnsHosts> hosts;
  if (o.hosts > 1) hosts = std::make_unique<NetnsHosts>("fleet", o.hosts);
  Json runs = Json::array();
  // Per N each sharing in turn, so that a drift of the machine falls on both alike.
  for (const int n : o.bicycles) {
    for (const auto& mode : o.domains) {
      Json run = RunOne(o, {.own_domains = mode == "own", .hosts = hosts.get()}, n);
      for (const auto& earlier : runs) {
        if (earlier["domains"] == run["domains"]) {
          run["ratio_to_first"] = Ratios(run, earlier);
          break;
        }
      }
      runs.push_back(std::move(run));
    }
  }
  for (auto& run : runs) {
    for (const auto& own : runs) {
      if (run["domains"] == "shared" && own["domains"] == "own" && own["bicycles"] == run["bicycles"]) {
        run["ratio_to_own"] = Ratios(run, own);
      }
    }
  }
  return {{"options",
           {{"bicycles", o.bicycles}, {"duration_s", o.duration_s}, {"middleware", o.middleware},
            {"partitions", o.partitions}, {"discovery", o.fleet_discovery ? "fleet" : "all"},
            {"phases", o.spread_phases ? "spread" : "free"}, {"domains", o.domains},
            {"hosts", o.hosts}, {"rt", o.rt}, {"cpus", process::ToString(o.cpus)}, {"domain", o.domain}}},
          {"runs", std::move(runs)}};
}

std::string FormatFleetBench(const Json& r) {
  std::ostringstream os;
  const auto& o = r["options"];
  const int hosts = o.value("hosts", 1);
  os << "fleet on " << (hosts == 1 ? std::string("one host") : std::to_string(hosts) + " hosts (network namespaces)")
     << ", " << o["middleware"].get<std::string>() << ", partitions "
     << o["partitions"].get<std::string>() << ", discovery " << o["discovery"].get<std::string>()
     << ", phases " << o["phases"].get<std::string>() << ", CPUs " << o.value("cpus", "any")
     << ", the paper's controlled run for " << o["duration_s"].get<double>() << " s in real time"
     << (o.value("rt", false) ? " (--rt)" : "") << "\n";
  os << "   N  domains  CPU/controller  CPU/plant  RSS/controller  discovery  latency p50   p99 median/worst  missing  x first (CPU, p99)  x own (CPU, p99)\n";
  char line[256];
  const auto ratios = [&line](const Json& x) {
    std::snprintf(line, sizeof line, "  %8.2f, %.2f", x["cpu_controller"].get<double>(), x["p99_median"].get<double>());
    return std::string(line);
  };
  for (const auto& run : r["runs"]) {
    const auto& l = run["latency_us"];
    std::snprintf(line, sizeof line, "%4d  %-7s  %12.2f %%  %7.2f %%  %11.1f MB  %7.2f s  %8.0f us  %7.0f / %5.0f us  %7d",
                  run["bicycles"].get<int>(), run.value("domains", "shared").c_str(),
                  run["cpu_pct"]["controller"]["mean"].get<double>(),
                  run["cpu_pct"]["plant"]["mean"].get<double>(),
                  run["rss_kb"]["controller"]["mean"].get<double>() / 1024.0,
                  run["discovery_s"].get<double>(), l["p50_median"].get<double>(),
                  l["p99_median"].get<double>(), l["p99_worst"].get<double>(),
                  run["missing_worst"].get<int>());
    os << line;
    os << (run.contains("ratio_to_first") ? ratios(run["ratio_to_first"]) + "  " : std::string(18, ' '));
    if (run.contains("ratio_to_own")) os << ratios(run["ratio_to_own"]);
    // first-alone: bicycle 1 had a CPU of its own; its controller against N = 1's.
    if (o.value("cpus", "any") == "first-alone") {
      std::snprintf(line, sizeof line, "  bicycle 1 alone: %.2f %%, p99 %.0f us",
                    run["cpu_pct"]["controller"]["bicycle_1"].get<double>(),
                    run["latency_us"]["p99_bicycle_1"].get<double>());
      os << line;
      if (run.contains("ratio_to_first")) {
        std::snprintf(line, sizeof line, " (%.2fx, %.2fx)", run["ratio_to_first"]["cpu_controller_bicycle_1"].get<double>(),
                      run["ratio_to_first"]["p99_bicycle_1"].get<double>());
        os << line;
      }
    }
    if (run.contains("link")) {
      std::snprintf(line, sizeof line, "  link %.1f kB/s per bicycle",
                    run["link"]["bytes_per_s_per_bicycle"].get<double>() / 1000.0);
      os << line;
    }
    if (run["fallen"].get<int>() > 0) os << "  (" << run["fallen"].get<int>() << " FELL)";
    os << "\n";
  }
  return os.str();
}

}  // namespace riderless::bench
