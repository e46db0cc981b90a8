// riderless-bench-live: what watching a run costs. Starts a real-time plant, a controller
// and a monitor, each with --http, and lets the bicycle balance for a quiet phase (nobody
// connected: the baseline), then a watched phase of the same length with the monitor's live
// page open in headless Chromium and one scraper reading all three /metrics every second
// (as deploy/prometheus.yml does). Per phase, from the plant's record and a stall witness: the
// periods missed (late or missing commands, overrun-skipped periods) and how many fell in a
// machine stall; and each service's CPU time from /proc, so the monitor's cost of serving the
// page reads as a ratio to the same run's quiet phase.
//
//   riderless-bench-live [--seconds 30] [--middleware X] [--domain D] [--port P] [--rt]

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/plant/recorder.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/process/stall_witness.h"
#include "run_phase.h"

namespace {

using namespace riderless;
using namespace std::chrono_literals;

struct Options {
  bus::BusOptions bus;
  double seconds = 30;
  int port = 18400;  // plant; controller +1, monitor +2
  bool rt = false;
};

// user + system CPU time of a process, s.
double CpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  std::getline(in, line);
  const auto close = line.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream f(line.substr(close + 2));
  std::string x;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && (f >> x); ++i) {
    if (i == 14) utime = std::stod(x);
    if (i == 15) stime = std::stod(x);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Cpu {
  double plant, controller, monitor;
};

int Run(const Options& o) {
  const std::string dir = process::ExecutableDir();
  const std::string mw(bus::ToString(o.bus.middleware)), domain = std::to_string(o.bus.domain_id);
  const auto http = [&](int k) { return "127.0.0.1:" + std::to_string(o.port + k); };
  const double run_s = 2 * o.seconds + 8.0;
  const std::string record = (std::filesystem::temp_directory_path() /
                              ("riderless-bench-live-" + std::to_string(::getpid()) + ".csv"))
                                 .string();
  std::vector<std::string> plant = {dir + "/riderless-plant", "--middleware", mw, "--domain",
                                    domain, "--scenario", "paper-controlled", "--mode",
                                    "realtime", "--duration", std::to_string(run_s), "--json",
                                    "--record", record, "--record-legs", "--http", http(0)};
  std::vector<std::string> ctl = {dir + "/riderless-controller", "--middleware", mw,
                                  "--domain", domain, "--http", http(1)};
  if (o.rt) {
    ctl.push_back("--rt");
    plant.push_back("--rt");
  }
  process::StallWitness witness;
  process::ChildProcess monitor({dir + "/riderless-monitor", "--middleware", mw, "--domain",
                                 domain, "--json", "--http", http(2)});
  process::ChildProcess controller(ctl);
  process::ChildProcess plant_p(plant);
  // Until the monitor has seen states for a second: the run is on.
  httplib::Client probe("127.0.0.1", o.port + 2);
  for (int i = 0; i < 200; ++i) {
    auto r = probe.Get("/metrics");
    if (r && r->body.find("riderless_states_received_total{bicycle_id=\"1\"} 1") != std::string::npos) break;
    std::this_thread::sleep_for(100ms);
  }
  std::this_thread::sleep_for(1s);
  const auto cpu = [&] {
    return Cpu{CpuSeconds(plant_p.pid()), CpuSeconds(controller.pid()), CpuSeconds(monitor.pid())};
  };
  const std::int64_t quiet_begin = bus::MonotonicNowNs();
  const Cpu c0 = cpu();
  std::cerr << "quiet phase, " << o.seconds << " s (nobody connected)\n";
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const std::int64_t watched_begin = bus::MonotonicNowNs();
  const Cpu c1 = cpu();
  std::cerr << "watched phase, " << o.seconds << " s (live page + 1 s scrapes of all three)\n";
  const std::string profile = record + ".chromium";
  process::ChildProcess browser({"/usr/bin/chromium", "--headless", "--no-sandbox",
                                 "--disable-gpu", "--user-data-dir=" + profile,
                                 "http://" + http(2) + "/"});
  std::atomic<bool> stop{false};
  std::atomic<int> scrapes{0};
  std::thread scraper([&] {
    while (!stop) {
      const auto next = std::chrono::steady_clock::now() + 1s;
      for (int k = 0; k < 3; ++k) {
        httplib::Client c("127.0.0.1", o.port + k);
        if (auto r = c.Get("/metrics"); r && r->status == 200) ++scrapes;
      }
      std::this_thread::sleep_until(next);
    }
  });
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const std::int64_t watched_end = bus::MonotonicNowNs();
  const Cpu c2 = cpu();
  stop = true;
  scraper.join();
  browser.Stop(SIGTERM, 5s);
  plant_p.Wait(std::chrono::milliseconds(static_cast<int>(run_s * 1000) + 30'000));
  controller.Stop(SIGINT, 5s);
  monitor.Stop(SIGINT, 5s);
  const std::vector<process::Stall> stalls = witness.Stop();
  const plant::Record rec = plant::ReadRecordFile(record);
  const auto missed = plant::MissedPeriods(rec, bench::kPeriodNs);
  nlohmann::json quiet = bench::Phase(rec, missed, quiet_begin, watched_begin, stalls);
  nlohmann::json watched = bench::Phase(rec, missed, watched_begin, watched_end, stalls);
  const auto percent = [&](double a, double b) { return 100.0 * (b - a) / o.seconds; };
  quiet["cpu_percent"] = {{"plant", percent(c0.plant, c1.plant)},
                          {"controller", percent(c0.controller, c1.controller)},
                          {"monitor", percent(c0.monitor, c1.monitor)}};
  watched["cpu_percent"] = {{"plant", percent(c1.plant, c2.plant)},
                            {"controller", percent(c1.controller, c2.controller)},
                            {"monitor", percent(c1.monitor, c2.monitor)}};
  watched["scrapes"] = scrapes.load();
  nlohmann::json out = {{"middleware", mw}, {"rt", o.rt}, {"seconds_per_phase", o.seconds},
                        {"quiet", quiet}, {"watched", watched},
                        {"machine_stalls", stalls.size()}};
  std::cout << out.dump(2) << std::endl;
  std::filesystem::remove(record);
  std::filesystem::remove_all(profile);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return process::RunMain("riderless-bench-live", [&] {
    CLI::App app{"riderless-bench-live: the cost of watching a run (live page + Prometheus "
                 "scrapes) against a quiet phase of the same run",
                 "riderless-bench-live"};
    app.footer("Exit status: 0 measured (one JSON object on stdout); 1 an error (said on "
               "stderr); 2 usage.");
    Options o;
    bus::AddBusOptions(app, o.bus, "operator");
    app.add_option("--seconds", o.seconds, "length of each phase")
        ->check(CLI::Range(2.0, 3600.0))
        ->capture_default_str();
    app.add_option("--port", o.port, "HTTP port of the plant; controller +1, monitor +2")
        ->check(CLI::Range(1024, 65000))
        ->capture_default_str();
    app.add_flag("--rt", o.rt, "plant and controller loops ask for SCHED_FIFO");
    process::ParseOrExit(app, argc, argv);
    return Run(o);
  });
}
