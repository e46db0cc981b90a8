// riderless-monitor: listens to state, the plant's status, command and gain acknowledgements
// (and the bus's own reader status), runs the rule engine and publishes Health on every level
// change.
//
// The period's logic is MonitorLoop's (monitor_loop.h, unit tested on scripted arrivals);
// this file is the process around it: the command line, the participant, the readers and
// the Health writer wired to the loop (bus_monitor_io.h), signals, the watchdog and --http.

#include <cstdio>
#include <iostream>
#include <limits>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "bus_monitor_io.h"
#include "live_view.h"
#include "riderless/bus/bus.h"
#include "riderless/live/http_server.h"
#include "riderless/live/process_metrics.h"
#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/monitor/config.h"
#include "riderless/monitor/monitor_loop.h"
#include "riderless/monitor/output.h"
#include "riderless/process/watchdog.h"
#include "riderless/process/cli.h"
#include "riderless/process/memory.h"
#include "riderless/process/shutdown.h"

namespace {

// The states the monitor's reader keeps per bicycle (see Run).
constexpr std::int32_t kStateHistoryPeriods = 10;

using namespace riderless;

constexpr int kExitMonitorFailed = 4;

struct Options {
  bus::BusOptions bus;
  std::uint32_t bicycle_id = 1;
  std::string config_path;
  bool json = false;
  double duration_s = 0;
  double period_ms = 10;
  bool print_config = false;
  bool publish_health = true;
  bool no_controller = false;
  bool lockstep = false;
  std::string http;  ///< --http ADDR:PORT: /metrics and the live page; empty: off
  std::string gains_path;  ///< --gains: judge deadline misses by this schedule's delay margin
};

// The schedule's delay margin per certified grid speed, as the deadline rule reads it.
std::vector<monitor::MonitorConfig::Deadline::MarginPoint> MarginOf(const std::string& path) {
  const gains::GainSchedule s = gains::ParseGainScheduleFile(path);
  std::vector<monitor::MonitorConfig::Deadline::MarginPoint> out;
  gains::DelayMarginOptions few;
  few.max_speeds = 21;  // a fast start; the rule interpolates between them
  for (const gains::DelayMarginAt& m : gains::ScheduleDelayMargin(s, s.model, few)) {
    // Beyond the computation's caps: more than anything a run will see.
    out.push_back({m.v, m.delay_ms.value_or(1e6), m.lost_periods.value_or(1 << 20)});
  }
  if (out.empty()) throw std::invalid_argument(path + ": no certified grid speed to judge by");
  return out;
}

// The rules' configuration: the file's (or the defaults), the period, and what the run's
// options turn off.
monitor::MonitorConfig ConfigFor(const Options& o) {
  monitor::MonitorConfig config;
  if (!o.config_path.empty()) config = monitor::LoadConfig(o.config_path);
  config.period_ns = static_cast<std::int64_t>(o.period_ms * 1e6);
  if (o.no_controller) config.liveness.expect_controller = false;
  if (o.lockstep) {
    // Lockstep runs as fast as the round trip: there is no period to hold, and the monitor
    // may well miss states of a best-effort stream at several kHz. Timing rules are off;
    // saturation, roll, liveness and gains stay.
    constexpr std::int64_t kNever = std::int64_t{1} << 62;
    config.deadline.jitter_warn_ns = kNever;
    config.deadline.jitter_error_ns = kNever;
    config.deadline.state_gap_warn = 1 << 30;
    config.deadline.state_gap_error = 1 << 30;
    config.deadline.bus_warn_misses = 1 << 30;
  }
  if (!o.gains_path.empty()) config.deadline.margin = MarginOf(o.gains_path);
  monitor::Validate(config, o.config_path.empty() ? "--period-ms" : o.config_path);
  return config;
}

// The live view (--http): metrics and the page, read by the HTTP threads lock-free.
struct LiveServer {
  std::unique_ptr<live::Registry> registry;
  std::unique_ptr<monitor::LiveView> view;
  std::unique_ptr<live::HttpServer> http;
};

// Throws std::runtime_error when the address is bad or taken.
LiveServer StartLiveView(const std::string& address, std::int64_t period_ns) {
  LiveServer l;
  l.registry = std::make_unique<live::Registry>();
  live::AddProcessMetrics(*l.registry);
  l.view = std::make_unique<monitor::LiveView>(*l.registry, period_ns);
  l.http = monitor::ServeLiveView(live::ParseListenAddress(address), *l.registry, *l.view);
  return l;
}

int Finish(const Options& o, const monitor::Summary& sum, std::int64_t start,
           std::uint64_t health_dropped, const monitor::HealthWriters* health);

int Run(const Options& o) {
  const monitor::MonitorConfig config = ConfigFor(o);
  if (o.print_config) {
    std::cout << monitor::ToJson(config) << "\n";
    return 0;
  }

  process::InstallShutdownHandlers();
  const std::int64_t start = bus::MonotonicNowNs();
  std::unique_ptr<bus::Participant> p;
  try {
    p = bus::CreateParticipant(o.bus);
  } catch (const bus::BusError& e) {
    std::cerr << "riderless-monitor: error: " << e.what() << "\n";
    return kExitMonitorFailed;
  }
  // Watching one bicycle: the middleware drops the others' samples (0: every bicycle).
  bus::ReaderFilter only;
  if (o.bicycle_id != 0) only.bicycle_id = o.bicycle_id;
  // The monitor is not a real-time process: on a busy host its reader thread can be late by
  // a period or more (measured: a twelve-bicycle secure fleet with --rt on two cores, where all
  // twelve bicycles lost one state at the same instant as the first plants ended), and the
  // topic's keep-last-1 would then lose each bicycle's older state to the newer one, which the
  // deadline rule reads as the plant's gap. Ten periods per bicycle keep what arrived; a real
  // gap is still one.
  bus::ReaderFilter deep = only;
  deep.history_depth = kStateHistoryPeriods;
  auto states = p->CreateReader<bus::State>(deep);
  auto statuses = p->CreateReader<bus::PlantStatus>(only);
  auto commands = p->CreateReader<bus::Command>(only);
  auto acks = p->CreateReader<bus::GainScheduleAck>(only);
  // Health: with per-bicycle partitions each bicycle's in its own partition, a monitor of
  // one bicycle's in that one's (health_writers.h, docs/fleet.md).
  std::unique_ptr<monitor::HealthWriters> health;
  if (o.publish_health) {
    health = std::make_unique<monitor::HealthWriters>(
        [&p](std::uint32_t id) { return p->CreateWriter<bus::Health>({.bicycle_id = id}); },
        o.bicycle_id != 0 || o.bus.partitions != bus::Partitions::kPerBicycle, o.bicycle_id);
  }
  const std::uint32_t source_id = process::ProcessSourceId();

  LiveServer live_server;
  if (!o.http.empty()) {
    try {
      live_server = StartLiveView(o.http, config.period_ns);
    } catch (const std::runtime_error& e) {
      std::cerr << "riderless-monitor: error: " << e.what() << " (--http)\n";
      return kExitMonitorFailed;
    }
    std::fprintf(stderr, "riderless-monitor: live page and /metrics on http://%s\n",
                 o.http.c_str());
  }
  monitor::BusMonitorInputs inputs(*states, *statuses, *commands, *acks);
  monitor::ProcessMonitorOutputs outputs(o.json, start, health.get(), live_server.view.get());
  monitor::MonitorLoop loop(
      {.config = config,
       .start_ns = start,
       .bicycle_id = o.bicycle_id == 0 ? std::nullopt : std::optional<std::uint32_t>(o.bicycle_id),
       .source_id = source_id,
       .end_ns = o.duration_s > 0 ? start + static_cast<std::int64_t>(o.duration_s * 1e9)
                                  : std::numeric_limits<std::int64_t>::max()},
      inputs, outputs);
  inputs.Start();

  std::fprintf(stderr,
               "riderless-monitor: watching %s on domain %d (%s), period %.3f ms, source %u\n",
               o.bicycle_id == 0 ? "every bicycle" : ("bicycle " + std::to_string(o.bicycle_id)).c_str(),
               o.bus.domain_id, std::string(bus::ToString(o.bus.middleware)).c_str(), o.period_ms,
               source_id);

  process::Watchdog watchdog;  // systemd (Type=notify, WatchdogSec=): fed from this loop
  watchdog.Ready("watching");
  while (!process::ShutdownRequested()) {
    watchdog.Beat();
    if (!loop.RunOnce()) break;
  }

  if (live_server.http) live_server.http->Stop();
  inputs.Stop();
  return Finish(o, loop.summary(), start, loop.health_dropped(), health.get());
}

// The run's summary: a human line (unless --json), then the JSON summary, always the last
// line of stdout (riderless run --json reads it); the exit code from the worst level.
int Finish(const Options& o, const monitor::Summary& sum, std::int64_t start,
           std::uint64_t health_dropped, const monitor::HealthWriters* health) {
  const double duration = static_cast<double>(bus::MonotonicNowNs() - start) / 1e9;
  if (!o.json) {
    std::cerr << "riderless-monitor: " << sum.states << " states, " << sum.commands
              << " commands, " << sum.acks << " acks in " << duration << " s; worst level "
              << monitor::LevelName(sum.worst) << "\n";
  }
  auto summary = monitor::SummaryJson(sum, duration);
  summary["health_dropped"] = health_dropped;  // level changes the bus refused to publish
  // Writers of Health, one per bicycle partition (health_writers.h), and the verdicts that
  // went through the watched bicycle's instead (past the limit, or a writer refused).
  summary["health_writers"] = health != nullptr ? health->writers() : 0;
  summary["health_overflowed"] = health != nullptr ? health->overflowed() : 0;
  std::cout << summary.dump() << std::endl;
  return monitor::ExitCode(sum.worst);
}

}  // namespace

int main(int argc, char** argv) {
  // Freed receive buffers go back to the system (process/memory.h).
  process::PinMallocThresholds();
  return process::RunMain("riderless-monitor", [&] {
    CLI::App app{
        "riderless-monitor: listens to state, plant status, command and gain acknowledgements, "
        "applies the health rules (saturation, deadline, roll, liveness, gains, link, "
        "intrusion) and publishes Health on riderless/health at every level change. Events go to stderr as log lines, or to "
        "stdout as JSON lines with --json; the run's summary is always the last line of "
        "stdout. Exit status: 0 worst level OK or WARN, 1 ERROR, 3 STALE, 2 usage, 4 the "
        "monitor failed.",
        "riderless-monitor"};
    Options o;
    bus::AddBusOptions(app, o.bus, "monitor");
    app.add_option("--bicycle-id", o.bicycle_id, "bicycle to watch (0: every bicycle seen)")
        ->capture_default_str();
    app.add_option("--config", o.config_path,
                   "thresholds, JSON riderless.monitor-config/1 (monitor/README.md)")
        ->check(CLI::ExistingFile);
    app.add_flag("--json", o.json, "events as one JSON object per line on stdout");
    app.add_option("--duration", o.duration_s, "stop after this many seconds (0: on SIGINT/SIGTERM)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--period-ms", o.period_ms, "the control period the rules measure against")
        ->check(CLI::Range(0.1, 10000.0))
        ->capture_default_str();
    app.add_flag("--print-config", o.print_config,
                 "print the thresholds in force (defaults + --config) as JSON and exit");
    app.add_flag("!--no-health", o.publish_health, "do not publish on riderless/health");
    app.add_flag("--no-controller", o.no_controller,
                 "uncontrolled run: no controller expected (liveness.expect_controller false)");
    app.add_flag("--lockstep", o.lockstep,
                 "the plant runs in lockstep: no period to hold, timing rules off");
    live::AddHttpOption(app, o.http, "/metrics (Prometheus) and the live page");
    app.add_option("--gains", o.gains_path,
                   "judge deadline misses by this gain schedule's delay margin (docs/latency.md): "
                   "late within it is WARN, ERROR only when control authority is lost")
        ->check(CLI::ExistingFile);
    process::ParseOrExit(app, argc, argv);
    return Run(o);
  });
}
