// riderless run: start plant, controller and monitor on this machine for a scenario, stop
// them cleanly, print the summary.
//
// Each service is its own process, exactly as when deployed on separate machines; this
// only saves typing three command lines and collecting three summaries.

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/bus/fleet_layout.h"
#include "riderless/bus/options.h"
#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/plant/link_command_source.h"
#include "riderless/plant/scenario.h"
#include "riderless/security/deployment.h"
#include "riderless/plant/recorder.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/process/data_dir.h"
#include "riderless/process/shutdown.h"
#include "run_plot.h"
#include "run_services.h"
#include "subcommand.h"
#include "fleet_verdict.h"
#include "verdict.h"

namespace riderless::tools {
namespace {

using riderless::process::ChildProcess;
using namespace std::chrono_literals;

// The last non-empty stdout line of a service, which by contract is its JSON summary.
// A service's stdout as JSON lines (what does not parse, e.g. a stray log line, is passed
// over): with --json every service ends with its summary line.
std::vector<nlohmann::json> JsonLines(const ChildProcess& p) {
  std::vector<nlohmann::json> out;
  for (const auto& line : p.StdoutLines()) {
    auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (!j.is_discarded()) out.push_back(std::move(j));
  }
  return out;
}

nlohmann::json LastJsonLine(const ChildProcess& p) {
  auto lines = JsonLines(p);
  return lines.empty() ? nlohmann::json(nullptr) : std::move(lines.back());
}

// The monitor's event lines (the summary last), so a run's summary says what the monitor saw
// and not only how bad it got.
nlohmann::json EventLines(const ChildProcess& p) {
  nlohmann::json events = nlohmann::json::array();
  for (auto& e : JsonLines(p)) {
    if (e.is_object() && e.contains("rule")) events.push_back(std::move(e));
  }
  return events;
}

std::string TemporaryRecordPath() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp != nullptr ? tmp : "/tmp") + "/riderless-run-" + std::to_string(::getpid()) + ".csv";
}

// --plot: the run's record drawn (run_plot.h). A run whose picture fails still has its
// verdict; the failure is said on stderr and the summary's "plot" is null.
bool DrawRun(const nlohmann::json& summary, const std::string& record, const std::string& path) {
  try {
    const auto& mw = summary["middleware"];
    RunPlotOptions plot;
    plot.title = summary["scenario"].get<std::string>() + " (" + summary["mode"].get<std::string>() +
                 "): plant " + mw["plant"].get<std::string>() +
                 (mw["controller"].is_string() ? ", controller " + mw["controller"].get<std::string>() : "");
    if (summary["plant"].is_object()) plot.torque_limit = summary["plant"].value("torque_limit_Nm", 1.5);
    PlotRun(plant::ReadRecordFile(record), path, plot);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "riderless run: no picture: " << e.what() << "\n";
    return false;
  }
}

std::unique_ptr<ChildProcess> Start(const std::vector<std::string>& argv,
                                    enum ChildProcess::Stderr err, std::vector<int> cpus = {}) {
  return std::make_unique<ChildProcess>(argv, std::map<std::string, std::string>{}, err, std::move(cpus));
}

// Where bicycle `id`'s services run under --cpus; empty: where this process may.
std::vector<int> CpusOf(const RunOptions& o, int id) {
  return riderless::process::CpusOfBicycle(o.cpus, id);
}

// --hardware-emulator: the board first (it makes the pty at `link`), the plant its gateway.
std::unique_ptr<ChildProcess> StartBoard(const RunOptions& o, const std::string& dir,
                                         const std::string& link) {
  std::vector<std::string> argv = {dir + "/riderless-board-emulator", "--pty", link, "--scenario",
                                   o.scenario, "--baud", std::to_string(o.baud)};
  if (o.duration) argv.insert(argv.end(), {"--duration", std::to_string(*o.duration)});
  if (!o.model.empty()) argv.insert(argv.end(), {"--model", o.model});
  if (o.rt) argv.push_back("--rt");
  argv.insert(argv.end(), o.board_args.begin(), o.board_args.end());
  auto board = Start(argv, ChildProcess::Stderr::kCapture);
  for (int i = 0; i < 250 && ::access(link.c_str(), F_OK) != 0 && board->Running(); ++i) {
    std::this_thread::sleep_for(20ms);
  }
  return board;
}

std::unique_ptr<ChildProcess> StartMonitor(const RunOptions& o, const std::string& dir,
                                           const std::string& monitor_mw, bool controlled) {
  auto argv = Common(dir + "/riderless-monitor", monitor_mw, o.domain, o.security);
  const auto fleet = FleetArgs(o, 0, "monitor");
  argv.insert(argv.end(), fleet.begin(), fleet.end());
  argv.push_back("--json");
  if (!controlled) argv.push_back("--no-controller");
  if (o.mode == "lockstep") argv.push_back("--lockstep");
  // Misses judged by the margin of the schedule the controller runs (issue 26).
  if (controlled) {
    argv.insert(argv.end(), {"--gains", o.gains.empty()
                                            ? process::DataFile("gains/schedules/paper-prototype.json")
                                            : o.gains});
  }
  argv.insert(argv.end(), o.monitor_args.begin(), o.monitor_args.end());
  auto monitor = Start(argv, ChildProcess::Stderr::kCapture);
  // Watching before the plant starts: a short uncontrolled lockstep run can end in a few
  // milliseconds, and a SIGINT that came before the monitor's handler ended it with 130.
  const auto until = std::chrono::steady_clock::now() + 30s;
  const auto watching = [&] {
    return monitor->Stderr().find("riderless-monitor: watching") != std::string::npos;
  };
  while (monitor->Running() && !watching() && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(5ms);
  }
  return monitor;
}

// The controller, and with --standby its hot standby.
void StartControllers(const RunOptions& o, const std::string& dir, const std::string& controller_mw,
                      std::unique_ptr<ChildProcess>& controller,
                      std::unique_ptr<ChildProcess>& standby, int bicycle_id = 1) {
  const auto command_line = [&](const std::string& role) {
    auto argv = Common(dir + "/riderless-controller", controller_mw, o.domain, o.security);
    const auto fleet = FleetArgs(o, bicycle_id, role);
    argv.insert(argv.end(), fleet.begin(), fleet.end());
    argv.push_back("--json");
    if (!o.gains.empty()) argv.insert(argv.end(), {"--gains", o.gains});
    if (!o.model.empty()) argv.insert(argv.end(), {"--model", o.model});
    if (o.rt) argv.push_back("--rt");
    // The same controller with a lower OWNERSHIP_STRENGTH: it computes every period and
    // the plant takes its commands when the primary stops (docs/failover.md).
    if (role == "standby") argv.push_back("--standby");
    if (role == "standby" && !o.security.empty() && o.bicycles <= 1) {
      argv.insert(argv.end(), {"--identity", "standby"});
    }
    argv.insert(argv.end(), o.controller_args.begin(), o.controller_args.end());
    return argv;
  };
  controller = Start(command_line("controller"), ChildProcess::Stderr::kInherit, CpusOf(o, bicycle_id));
  if (o.standby) standby = Start(command_line("standby"), ChildProcess::Stderr::kInherit, CpusOf(o, bicycle_id));
}

// The plant: the board's gateway on `link` (the board's clock paces the run and its scenario
// says when it is over), else the scenario simulated.
std::unique_ptr<ChildProcess> StartPlant(const RunOptions& o, const std::string& dir,
                                         const std::string& plant_mw, bool controlled,
                                         const std::string& record, const std::string& link,
                                         int bicycle_id = 1) {
  auto argv = Common(dir + "/riderless-plant", plant_mw, o.domain, o.security);
  const auto fleet = FleetArgs(o, bicycle_id, "plant");
  argv.insert(argv.end(), fleet.begin(), fleet.end());
  if (!link.empty()) {
    argv.insert(argv.end(), {"--hardware", link, "--baud", std::to_string(o.baud), "--json"});
  } else {
    argv.insert(argv.end(), {"--scenario", o.scenario, "--mode", o.mode, "--json"});
    if (o.duration) argv.insert(argv.end(), {"--duration", std::to_string(*o.duration)});
  }
  if (!controlled) argv.push_back("--no-controller");
  if (!record.empty()) argv.insert(argv.end(), {"--record", record});
  if (o.record_legs) argv.push_back("--record-legs");
  if (o.record_estimate) argv.push_back("--record-estimate");
  if (!o.link_spec.empty()) argv.insert(argv.end(), {"--link", o.link_spec});
  // The staleness budget from the delay margin of the schedule the controller runs (issue
  // 26), unless a number is given.
  if (controlled && link.empty() && !o.staleness_budget_ms) {
    argv.insert(argv.end(), {"--gains", o.gains.empty()
                                            ? process::DataFile("gains/schedules/paper-prototype.json")
                                            : o.gains});
  }
  if (o.staleness_budget_ms) {
    argv.insert(argv.end(), {"--staleness-budget-ms", std::to_string(*o.staleness_budget_ms)});
  }
  if (!o.model.empty()) argv.insert(argv.end(), {"--model", o.model});
  if (o.rt) argv.push_back("--rt");
  argv.insert(argv.end(), o.plant_args.begin(), o.plant_args.end());
  return Start(argv, ChildProcess::Stderr::kInherit, CpusOf(o, bicycle_id));
}

// How much of the schedule's delay margin the run's command latency used (issue 26): the
// margin at the slowest speed of the scenario (where it is smallest for the shipped
// schedule; the minimum over the run's speeds in any case), against the plant's p99.
nlohmann::json MarginUsed(const RunOptions& o, const nlohmann::json& plant) {
  try {
    const std::string path =
        o.gains.empty() ? process::DataFile("gains/schedules/paper-prototype.json") : o.gains;
    const gains::GainSchedule schedule = gains::ParseGainScheduleFile(path);
    const std::vector<gains::DelayMarginAt> margins = gains::ScheduleDelayMargin(schedule, schedule.model);
    const plant::Scenario scenario = plant::LoadScenario(o.scenario);
    const double duration = o.duration.value_or(scenario.duration);
    std::vector<double> speeds;
    for (double t = 0; t <= duration; t += 0.05) speeds.push_back(scenario.speed.At(t));
    const auto least = gains::LeastDelayMargin(margins, speeds);
    if (!least || !plant.is_object() || !plant.contains("latency_us")) return nullptr;
    const double p99_ms = plant["latency_us"].value("p99", 0.0) / 1e3;
    const auto [v_min, v_max] = std::minmax_element(speeds.begin(), speeds.end());
    return {{"schedule", path},         {"speeds", {*v_min, *v_max}}, {"margin_ms", least->delay_ms},
            {"at_speed", least->v},     {"latency_p99_ms", p99_ms},   {"share", p99_ms / least->delay_ms}};
  } catch (const std::exception&) {
    return nullptr;  // a schedule the controller refused says so itself; no margin then
  }
}

// The plant ends the run (duration reached, or fallen); Ctrl-C ends it early, and so does the
// controller's exit when no standby is left to steer. Returns the plant's exit code.
int WaitForPlant(ChildProcess& plant, ChildProcess* controller, ChildProcess* standby,
                 bool& interrupted) {
  int plant_rc = -1;
  while ((plant_rc = plant.Wait(20ms)) == -1) {
    if (riderless::process::ShutdownRequested()) {
      interrupted = true;
      return plant.Stop(SIGINT, 5s);
    }
    // With a standby, one controller may stop: the other steers (that is the point).
    if (controller && !controller->Running() && !(standby && standby->Running())) {
      std::cerr << "riderless run: the controller exited early (code " << controller->Wait(0ms)
                << ")\n";
      return plant.Stop(SIGINT, 5s);
    }
  }
  return plant_rc;
}

// One bicycle of a fleet run: its services, and its plant's exit code (-1 while it runs, -2
// when it was never started: a Ctrl-C during the fleet's start).
struct FleetMember {
  int id;
  std::string plant_mw, controller_mw;
  std::unique_ptr<ChildProcess> controller, standby, plant;
  int plant_rc = -1;
};

// Sleeps `gap` in slices, so that a Ctrl-C during a long start is heard at once; false if
// one came.
bool SleepUnlessShutdown(std::chrono::milliseconds gap) {
  for (auto waited = 0ms; waited < gap && !riderless::process::ShutdownRequested(); waited += 20ms) {
    std::this_thread::sleep_for(std::min<std::chrono::milliseconds>(20ms, gap - waited));
  }
  return !riderless::process::ShutdownRequested();
}

// Starts each bicycle's controller (and standby), then its plant, `gap` after the bicycle
// before; false if a shutdown came first (the bicycles not started keep no plant).
bool StartBicycles(const RunOptions& o, const std::string& dir, bool controlled,
                   std::chrono::milliseconds gap, std::vector<FleetMember>& fleet) {
  for (auto& m : fleet) {
    if (!SleepUnlessShutdown(m.id > 1 ? gap : 0ms)) {
      for (auto& rest : fleet) {
        if (!rest.plant) rest.plant_rc = -2;
      }
      return false;
    }
    if (controlled) StartControllers(o, dir, m.controller_mw, m.controller, m.standby, m.id);
    m.plant = StartPlant(o, dir, m.plant_mw, controlled, "", "", m.id);
  }
  return true;
}

// --bicycles N: one monitor of all of them, then per bicycle its controller (and standby) and
// its plant; the run ends when every plant has. Each bicycle is judged as a run of one on its
// share of the summary, and the fleet by them all (fleet_verdict.h).
int RunFleet(const RunOptions& o, const std::string& dir, const std::string& plant_mw,
             const std::string& controller_mw, const std::string& monitor_mw, bool controlled) {
  static const std::pair<const char*, const char*> kPairings[] = {
      {"cyclonedds", "cyclonedds"}, {"cyclonedds", "fastdds"}, {"fastdds", "cyclonedds"}, {"fastdds", "fastdds"}};
  riderless::process::InstallShutdownHandlers();
  std::vector<FleetMember> fleet;
  for (int id = 1; id <= o.bicycles; ++id) {
    const auto& pairing = kPairings[(id - 1) % 4];
    fleet.push_back({id, o.mixed_vendors ? pairing.first : plant_mw,
                     o.mixed_vendors ? pairing.second : controller_mw, nullptr, nullptr, nullptr});
  }
  const bus::FleetLayout layout = FleetLayoutOf(o);
  if (const auto w = bus::FleetPortsWarning(o.domain, bus::FleetMaxParticipantIndex(layout)); !w.empty()) {
    std::cerr << "riderless run: warning: " << w << "\n";
  }
  std::cerr << "riderless run: " << o.bicycles << " bicycles on domain " << o.domain
            << "; a tool that watches them (echo, topics, gains push) needs --max-participants "
            << bus::FleetMaxParticipantIndex(layout) << " --partitions " << o.partitions << "\n";
  std::unique_ptr<ChildProcess> monitor;
  if (!o.no_monitor) monitor = StartMonitor(o, dir, monitor_mw, controlled);
  // Secure, the bicycles start in turn: DDS Security handshakes started all at once on a
  // loaded host lose some Cyclone DDS 0.10 -> Fast DDS 2.9 pairs for good (the final message
  // not taken, Cyclone's side already done: docs/fleet.md, "DDS Security").
  const auto gap = std::chrono::milliseconds(
      o.start_gap_ms.value_or(o.security.empty() ? 0 : kSecureFleetStartGapMs));
  bool interrupted = !StartBicycles(o, dir, controlled, gap, fleet);
  for (bool running = true; running;) {
    running = false;
    for (auto& m : fleet) {
      if (m.plant_rc == -1) m.plant_rc = m.plant->Wait(running ? 0ms : 20ms);
      running = running || m.plant_rc == -1;
    }
    if (running && riderless::process::ShutdownRequested()) {
      interrupted = true;
      for (auto& m : fleet) {
        if (m.plant_rc == -1) m.plant_rc = m.plant->Stop(SIGINT, 5s);
      }
      running = false;
    }
  }
  if (monitor) ::kill(monitor->pid(), SIGINT);
  for (auto& m : fleet) {
    for (auto* c : {m.controller.get(), m.standby.get()}) {
      if (c) ::kill(c->pid(), SIGINT);
    }
  }
  nlohmann::json bicycles = nlohmann::json::array();
  for (auto& m : fleet) {
    nlohmann::json codes = {{"plant", m.plant_rc}, {"controller", m.controller ? m.controller->Stop(SIGINT, 5s) : 0}};
    if (m.standby) codes["standby"] = m.standby->Stop(SIGINT, 5s);
    bicycles.push_back({{"id", m.id},
                        {"middleware", {{"plant", m.plant_mw}, {"controller", controlled ? nlohmann::json(m.controller_mw) : nullptr}}},
                        {"plant", m.plant ? LastJsonLine(*m.plant) : nullptr},
                        {"controller", m.controller ? LastJsonLine(*m.controller) : nullptr},
                        {"standby", m.standby ? LastJsonLine(*m.standby) : nullptr},
                        {"exit_codes", std::move(codes)}});
  }
  const int monitor_rc = monitor ? monitor->Stop(SIGINT, 5s) : 0;
  nlohmann::json summary = {{"scenario", o.scenario},
                            {"mode", o.mode},
                            {"domain", o.domain},
                            {"partitions", o.partitions},
                            {"participants", bus::FleetParticipants(layout)},
                            {"start_gap_ms", gap.count()},
                            {"cpus", riderless::process::ToString(o.cpus)},
                            {"monitor_middleware", o.no_monitor ? nlohmann::json(nullptr) : nlohmann::json(monitor_mw)},
                            {"monitor", monitor ? LastJsonLine(*monitor) : nullptr},
                            {"monitor_events", monitor ? EventLines(*monitor) : nullptr},
                            {"exit_codes", {{"monitor", monitor_rc}}},
                            {"interrupted", interrupted},
                            {"bicycles", std::move(bicycles)}};
  const FleetVerdict verdict = JudgeFleet(summary);
  summary["verdict"] = verdict.ToJson();
  if (o.json) {
    std::cout << summary.dump() << std::endl;
  } else {
    std::cout << FormatFleetVerdict(summary, verdict) << std::flush;
  }
  return verdict.exit_code;
}

// What a fleet run does not do yet; "" when `o` is fine.
std::string FleetProblem(const RunOptions& o) {
  if (o.bicycles <= 1) return "";
  const bus::FleetLayout layout = FleetLayoutOf(o);
  if (bus::FleetParticipants(layout) > bus::kMaxFleetParticipants) {
    return std::to_string(o.bicycles) + " bicycles are " + std::to_string(bus::FleetParticipants(layout)) +
           " participants; RTPS allows 120 per host and domain, a fleet 119: run them on more "
           "hosts or domains";
  }
  if (!bus::HasRtpsPorts(o.domain, bus::FleetMaxParticipantIndex(layout))) {
    return "a fleet of " + std::to_string(o.bicycles) + " bicycles needs participant indices up to " +
           std::to_string(bus::FleetMaxParticipantIndex(layout)) + ", which domain " +
           std::to_string(o.domain) + " has no ports for: use a lower domain";
  }
  if (o.hardware_emulator) return "--bicycles with --hardware-emulator: one board, one bicycle";
  if (!o.plot.empty() || !o.record.empty()) return "--bicycles with --plot or --record is not built yet";
  return "";
}

int Run(const RunOptions& o) {
  if (const std::string problem = FleetProblem(o); !problem.empty()) {
    std::cerr << "riderless run: " << problem << "\n";
    return 2;
  }
  const std::string dir = riderless::process::ExecutableDir();
  const std::string default_mw(riderless::bus::ToString(riderless::bus::DefaultMiddleware()));
  const std::string plant_mw = o.plant_mw.empty() ? default_mw : o.plant_mw;
  const std::string controller_mw = o.controller_mw.empty() ? default_mw : o.controller_mw;
  const std::string monitor_mw = o.monitor_mw.empty() ? plant_mw : o.monitor_mw;
  // The scenario says whether it has a controller (a file's "controlled": false too); read
  // here as the plant will, so a bad file stops the run before any service starts.
  const bool controlled = !o.no_controller && riderless::plant::LoadScenario(o.scenario).controlled;
  CheckSecurityUpFront(o, SecurityRoles(o, plant_mw, controller_mw, monitor_mw, controlled));
  if (o.bicycles > 1) return RunFleet(o, dir, plant_mw, controller_mw, monitor_mw, controlled);
  // A picture needs the record: the user's, or one of our own for the time of the run.
  const std::string record = !o.record.empty() || o.plot.empty() ? o.record : TemporaryRecordPath();
  riderless::process::InstallShutdownHandlers();

  std::unique_ptr<ChildProcess> monitor, controller, standby, plant, board;
  const std::string link = "/tmp/riderless-board-" + std::to_string(::getpid());
  if (o.hardware_emulator) board = StartBoard(o, dir, link);
  if (!o.no_monitor) monitor = StartMonitor(o, dir, monitor_mw, controlled);
  if (controlled) StartControllers(o, dir, controller_mw, controller, standby);
  plant = StartPlant(o, dir, plant_mw, controlled, record, board ? link : "");
  bool interrupted = false;
  const int plant_rc = WaitForPlant(*plant, controller.get(), standby.get(), interrupted);
  // Both at once, right after the plant: the plant's last state told them the run ended, and
  // neither has anything left to do (the monitor would report a controller left running
  // and then stopped as a loss).
  if (monitor) ::kill(monitor->pid(), SIGINT);
  if (controller) ::kill(controller->pid(), SIGINT);
  if (standby) ::kill(standby->pid(), SIGINT);
  const int monitor_rc = monitor ? monitor->Stop(SIGINT, 5s) : 0;
  const int controller_rc = controller ? controller->Stop(SIGINT, 5s) : 0;
  const int standby_rc = standby ? standby->Stop(SIGINT, 5s) : 0;
  if (monitor && !monitor->Stderr().empty() && !o.json) std::cerr << monitor->Stderr();
  // The board lingers half a second after its run, then prints its summary.
  const int board_rc = board ? (board->Wait(5s) == -1 ? board->Stop(SIGINT, 5s) : board->Wait(0ms)) : 0;
  if (board) ::unlink(link.c_str());

  nlohmann::json summary = {{"scenario", o.scenario},
                            {"mode", o.mode},
                            {"domain", o.domain},
                            {"middleware",
                             {{"plant", plant_mw},
                              {"controller", controlled ? nlohmann::json(controller_mw) : nullptr},
                              {"monitor", o.no_monitor ? nlohmann::json(nullptr) : nlohmann::json(monitor_mw)}}},
                            {"plant", LastJsonLine(*plant)},
                            {"controller", controller ? LastJsonLine(*controller) : nullptr},
                            {"standby", standby ? LastJsonLine(*standby) : nullptr},
                            {"monitor", monitor ? LastJsonLine(*monitor) : nullptr},
                            {"monitor_events", monitor ? EventLines(*monitor) : nullptr},
                            {"exit_codes",
                             {{"plant", plant_rc}, {"controller", controller_rc}, {"monitor", monitor_rc}}},
                            {"interrupted", interrupted}};
  if (standby) summary["exit_codes"]["standby"] = standby_rc;
  if (board) {
    summary["mode"] = "hardware-emulator";
    summary["board"] = LastJsonLine(*board);
    summary["exit_codes"]["board"] = board_rc;
  }
  if (controlled && !board) summary["delay_margin"] = MarginUsed(o, summary["plant"]);
  const RunVerdict verdict = JudgeRun(summary);
  summary["verdict"] = verdict.ToJson();
  if (!o.plot.empty()) {
    summary["plot"] = DrawRun(summary, record, o.plot) ? nlohmann::json(o.plot) : nlohmann::json(nullptr);
    if (record != o.record) std::filesystem::remove(record);
  }
  if (o.json) {
    std::cout << summary.dump() << std::endl;
  } else {
    std::cout << FormatVerdict(summary, verdict) << std::flush;
  }
  return verdict.exit_code;
}

// --bicycles and what goes with it: a fleet on one domain (issue 28, docs/fleet.md).
void AddFleetOptions(CLI::App& run, const std::shared_ptr<RunOptions>& o) {
  run.add_option("--bicycles", o->bicycles,
                 "a fleet on one domain: N bicycles (ids 1..N, a plant and a controller each, "
                 "and a standby with --standby) and one monitor of all; a verdict line per "
                 "bicycle and one for the fleet (docs/fleet.md)")
      ->check(CLI::Range(1, 59))
      ->capture_default_str();
  run.add_flag("--mixed-vendors", o->mixed_vendors,
               "with --bicycles: the four plant:controller vendor pairings in turn");
  run.add_option("--start-gap-ms", o->start_gap_ms,
                 "with --bicycles: ms between one bicycle's start and the next's (default 0, with "
                 "--security " + std::to_string(kSecureFleetStartGapMs) + ")")
      ->check(CLI::Range(0, 10000));
  run.add_option("--partitions", o->partitions,
                 "with --bicycles: default | bicycle (each bicycle's endpoints in its own DDS "
                 "partition; the default for a fleet)")
      ->check(CLI::IsMember({"default", "bicycle"}))
      ->capture_default_str();
  run.add_option_function<std::string>(
         "--cpus", [o](const std::string& v) { o->cpus = riderless::process::ParseCpuPlacement(v); },
         "any: each service where the scheduler puts it (default); bicycle: a bicycle's plant, "
         "controller and standby on one CPU, bicycle i on the ((i-1) mod C)-th usable CPU: about "
         "30 % less CPU per service; pair it with --rt, without which the latency's tail grows "
         "(docs/fleet.md, \"CPU placement\")")
      ->check(CLI::IsMember({"any", "bicycle"}));
}

}  // namespace

Subcommand AddRun(CLI::App& riderless) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* run = riderless.add_subcommand(
      "run",
      "start plant, controller and monitor on this machine for a scenario and say whether the "
      "bicycle stayed up");
  run->footer(
      "Prints a verdict of about ten lines (upright or fell and when, roll, torque against the "
      "limit, latency, missed periods, the monitor's levels and alarms, the schedule); --json "
      "prints the whole summary as one JSON object instead, with the verdict under \"verdict\".\n"
      "Exit status: 0 the run did what its scenario expects (a controlled bicycle stayed up "
      "and the monitor ended at OK or WARN; an uncontrolled one may fall); 1 a controlled "
      "bicycle fell, the monitor ended at ERROR or STALE, or a service failed; 2 usage; 130 "
      "interrupted (Ctrl-C). In lockstep, time follows the commands, so the monitor's timing "
      "alarms (deadline, liveness) measure the machine's load: listed, not failures.");
  std::string named;
  for (const auto& n : riderless::plant::NamedScenarioNames()) named += n + " | ";
  run->add_option("--scenario", o->scenario, named + "scenario file")
      ->capture_default_str();
  const auto mw = CLI::IsMember({"fastdds", "cyclonedds"});
  run->add_option("--plant-middleware", o->plant_mw, "fastdds | cyclonedds (default: $RIDERLESS_MIDDLEWARE, else cyclonedds)")->check(mw);
  run->add_option("--controller-middleware", o->controller_mw, "fastdds | cyclonedds")->check(mw);
  run->add_option("--monitor-middleware", o->monitor_mw, "fastdds | cyclonedds (default: the plant's)")->check(mw);
  run->add_option("--mode", o->mode, "realtime: a 10 ms timer; lockstep: time advances with each command")
      ->check(CLI::IsMember({"realtime", "lockstep"}))
      ->capture_default_str();
  run->add_option("--gains", o->gains, "gain schedule file (default: the shipped schedule for the paper's prototype)");
  run->add_option("--model", o->model, "paper | benchmark | bicycle parameter file");
  run->add_option("--duration", o->duration, "override the scenario's duration, s");
  auto* record = run->add_option("--record", o->record, "the plant writes every period to this CSV file");
  run->add_flag("--record-legs", o->record_legs,
                "the record also says where each period's latency went (plant/README.md)")
      ->needs(record);
  run->add_flag("--record-estimate", o->record_estimate,
                "the record also has the state the controller was given beside the true one "
                "and the gyro's bias, true and estimated (with --plant-arg=--sensors: the "
                "estimator's; plant/README.md)")
      ->needs(record);
  run->add_option(
      "--link", o->link_spec,
      "the plant's commands through a modelled link: a profile (ethernet, wifi, "
      "wifi-congested, lte) or delay=MS,jitter=MS,loss=P,burst=N,...; one way each "
      "(docs/latency.md); with --mode lockstep the only latency the bicycle feels")
      ->check(CLI::Validator(plant::LinkSpecProblem, "SPEC"));
  run->add_option("--staleness-budget-ms", o->staleness_budget_ms,
                  "the plant drops a command for an earlier state older than this on arrival "
                  "(default: the schedule's delay margin at the bicycle's speed)")
      ->check(CLI::Range(0.0, 310.0));
  run->add_option("--plot", o->plot,
                  "draw the run to FILE.png or FILE.svg: roll, steer, torque against the limit, "
                  "speed, roll disturbance, command latency (as `riderless plot`)")
      ->check(PictureFile);
  run->add_option("--domain", o->domain, "DDS domain id (default: $RIDERLESS_DOMAIN, else 0)")
      ->envname("RIDERLESS_DOMAIN")
      ->check(CLI::Range(0, riderless::bus::kMaxDomainId));
  run->add_flag("--json", o->json, "print one JSON object instead of the verdict: {\"plant\":…, \"controller\":…, \"monitor\":…, \"monitor_events\": […], \"verdict\":…}");
  run->add_flag("--no-monitor", o->no_monitor, "do not start the monitor");
  run->add_flag("--no-controller", o->no_controller, "run without a controller (the bicycle falls)");
  run->add_option("--security", o->security,
                  "DDS Security: a directory made by `riderless security init`; each service "
                  "uses its own identity (default: $RIDERLESS_SECURITY, else plain DDS)")
      ->envname("RIDERLESS_SECURITY");
  run->add_flag("--require-security", o->require_security,
                "refuse to start without --security (fail closed; default: "
                "$RIDERLESS_REQUIRE_SECURITY=1)")
      ->envname("RIDERLESS_REQUIRE_SECURITY");
  run->add_flag("--standby", o->standby,
                "also start a hot standby controller (riderless-controller --standby): it takes "
                "over when the primary stops");
  AddFleetOptions(*run, o);
  run->add_flag("--rt", o->rt, "plant and controller loops ask for SCHED_FIFO and locked memory");
  run->add_option("--plant-arg", o->plant_args, "extra argument for riderless-plant (repeatable)");
  run->add_option("--controller-arg", o->controller_args, "extra argument for riderless-controller (repeatable)");
  run->add_option("--monitor-arg", o->monitor_args, "extra argument for riderless-monitor (repeatable)");
  run->add_flag("--hardware-emulator", o->hardware_emulator,
                "close the loop through the serial code path: riderless-board-emulator on a pty, "
                "the plant as its gateway (riderless-plant --hardware); the summary adds \"board\"");
  run->add_option("--baud", o->baud, "with --hardware-emulator: the serial line's baud rate")
      ->capture_default_str();
  run->add_option("--board-arg", o->board_args,
                  "with --hardware-emulator: extra argument for riderless-board-emulator (repeatable)");
  return {run, [o] { return Run(*o); }};
}

}  // namespace riderless::tools
