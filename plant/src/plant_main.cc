// riderless-plant: the simulated bicycle.
//
// Modes (one per run):
//   --eigenvalues   model inspection: eigenvalues over a speed range, weave/capsize speeds,
//                   optionally a plot (no simulation)
//   --scenario      a run of the scenario, in one of three --mode s:
//                   realtime  on the bus, State every 10 ms on an absolute-time timer
//                   lockstep  on the bus, time advances when the answering Command arrives
//                   offline   no DDS: an in-process fixed gain vector (--gains-vector) or none
// All three drive the same PlantLoop::Tick(); only the CommandSource and the pacing differ
// (plant_service.cc for the bus modes).

#include <array>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/model/model_loader.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/hardware_gateway.h"
#include "riderless/plant/model_inspection.h"
#include "riderless/plant/link_command_source.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/run_summary.h"
#include "riderless/plant/scenario.h"
#include "riderless/bus/options.h"
#include "riderless/live/http_server.h"
#include "riderless/process/cli.h"
#include "riderless/process/memory.h"
#include "riderless/process/realtime.h"
#include "riderless/process/shutdown.h"
#include "hardware_service.h"
#include "plant_service.h"

namespace {

using riderless::plant::CommandSource;

struct Options {
  std::optional<std::string> model;
  bool eigenvalues = false;
  std::string speeds = "0:10:0.5";
  bool json = false;
  std::string plot;
  std::string scenario;
  std::string gains_vector;
  bool no_controller = false;
  std::optional<double> duration;
  std::string record;
  bool record_legs = false;
  bool record_estimate = false;
  bool sensors = false;
  std::uint64_t seed = 1;
  std::optional<double> speed_scale;
  std::string link;                   // --link SPEC; empty: none
  double staleness_budget_ms = 70;    // --staleness-budget-ms
  std::string gains_path;             // --gains: the staleness budget from its delay margin
  std::optional<double> torque_limit;
  std::optional<double> fall_angle_deg;
  std::string mode;  // "" = offline with --gains-vector, else realtime
  riderless::plant::BusRunOptions bus_run;
  std::string hardware;  // the board's serial device
  int baud = 460800;
  std::string speed_profile;
  riderless::plant::HardwareRunOptions hw;
};

std::array<double, 4> ParseGains(const std::string& text) {
  std::array<double, 4> k{};
  std::stringstream in(text);
  std::string part;
  int n = 0;
  while (std::getline(in, part, ',')) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (n >= 4 || used != part.size() || part.empty() || !std::isfinite(x)) {
      throw std::invalid_argument("--gains-vector '" + text +
                                  "': expected four finite numbers k_phi,k_delta,k_phi_dot,"
                                  "k_delta_dot (u = K·x, N·m/rad and N·m·s/rad)");
    }
    k[n++] = x;
  }
  if (n != 4) {
    throw std::invalid_argument("--gains-vector '" + text + "': " + std::to_string(n) +
                                " numbers; expected four k_phi,k_delta,k_phi_dot,k_delta_dot");
  }
  return k;
}

int RunEigenvalues(const Options& o) {
  const auto model = riderless::model::LoadModel(o.model.value_or("paper"));
  const auto range = riderless::plant::ParseSpeedRange(o.speeds);
  const nlohmann::json report = riderless::plant::EigenvalueReport(model, range);
  if (!o.plot.empty()) riderless::plant::PlotEigenvalues(report, o.plot);
  if (o.json) {
    std::cout << report.dump() << "\n";
    return 0;
  }
  auto speed = [](const nlohmann::json& j) {
    return j.is_null() ? std::string("none in [0, 20] m/s") : std::to_string(j.get<double>()) + " m/s";
  };
  std::cout << "model " << model.name() << " (" << model.source() << ")\n"
            << "weave speed   " << speed(report["weave_speed"]) << "\n"
            << "capsize speed " << speed(report["capsize_speed"]) << "\n";
  for (const auto& s : report["speeds"]) {
    std::printf("v = %6.3f m/s:", s["v"].get<double>());
    for (const auto& z : s["eigenvalues"])
      std::printf("  %9.4f%+9.4fi", z[0].get<double>(), z[1].get<double>());
    std::printf("\n");
  }
  return 0;
}

// The simulation loop for any command source. The DDS modes add pacing (clock_nanosleep
// with TIMER_ABSTIME, or waiting for the answering command) around loop.Tick().
nlohmann::json RunSimulation(riderless::plant::BicycleSimulator& sim, CommandSource& source,
                             double duration, const std::string& record_path,
                             riderless::plant::RecordLayout layout) {
  std::unique_ptr<riderless::plant::Recorder> recorder;
  if (!record_path.empty()) {
    recorder = std::make_unique<riderless::plant::Recorder>(record_path, layout);
  }
  riderless::plant::RunSummary summary(sim.period());
  riderless::plant::PlantLoop loop(sim, source, summary, recorder.get(), duration);
  for (;;) {
    const auto r = loop.Tick();
    if (!r.ran) break;
    if (r.rejected_burst_started) {
      spdlog::warn("t = {:.2f} s: rejected steering command {} (non-finite or |u| > {} N·m); "
                   "holding the last valid torque {} N·m",
                   sim.t(), r.command.torque, sim.config().plausible_torque,
                   sim.last_valid_torque());
    }
  }
  loop.Finish();
  if (recorder) {
    recorder->Stop();
    summary.SetDroppedRows(recorder->dropped());
  }
  return summary.ToJson();
}

// The staleness budget: the delay margin of the schedule the controller runs (--gains), per
// speed, else one number (--staleness-budget-ms).
riderless::plant::StalenessBudget StalenessFrom(const Options& o) {
  if (o.gains_path.empty()) return riderless::plant::StalenessBudget(o.staleness_budget_ms * 1e-3);
  const riderless::gains::GainSchedule s = riderless::gains::ParseGainScheduleFile(o.gains_path);
  std::vector<std::pair<double, double>> points;
  riderless::gains::DelayMarginOptions few;
  few.max_speeds = 21;  // a fast start, before the bus; the budget interpolates between them
  for (const auto& m : riderless::gains::ScheduleDelayMargin(s, s.model, few)) {
    // Beyond the computation's cap: the arbiter's own limit takes over.
    points.emplace_back(m.v, m.delay_ms.value_or(1e3) * 1e-3);
  }
  if (points.empty()) throw std::invalid_argument("--gains " + o.gains_path + ": no certified grid speed");
  return riderless::plant::StalenessBudget(std::move(points));
}

riderless::plant::LinkOptions LinkOptionsFrom(const Options& o,
                                              const riderless::plant::StalenessBudget& budget) {
  riderless::plant::LinkOptions l;
  l.spec = riderless::plant::ParseLinkSpec(o.link);
  l.budget = budget;
  return l;
}

int RunScenario(const Options& o) {
  riderless::plant::Scenario scenario = riderless::plant::LoadScenario(o.scenario);
  const std::string model_spec = o.model.value_or(scenario.model.value_or("paper"));
  const auto model = riderless::model::LoadModel(model_spec);
  if (o.fall_angle_deg) {
    if (!(*o.fall_angle_deg > 0 && *o.fall_angle_deg <= 90))
      throw std::invalid_argument("--fall-angle-deg: expected an angle in (0, 90] degrees");
    scenario.fall_angle = *o.fall_angle_deg * M_PI / 180.0;
  }
  if (o.torque_limit) scenario.torque_limit = *o.torque_limit;
  const double duration = o.duration.value_or(scenario.duration);

  riderless::plant::SimulatorConfig config;
  config.sensors.enabled = o.sensors;
  config.sensors.seed = o.seed;
  if (o.speed_scale) config.sensors.speed_scale = *o.speed_scale;
  riderless::plant::BicycleSimulator sim = riderless::plant::MakeSimulator(scenario, model, config);

  std::unique_ptr<CommandSource> source;
  const bool controlled = scenario.controlled && !o.no_controller;
  const std::string mode = !o.mode.empty() ? o.mode : (o.gains_vector.empty() ? "realtime" : "offline");
  if (mode != "offline") {
    if (!o.gains_vector.empty()) {
      throw std::invalid_argument("--gains-vector is for --mode offline; on the bus the gains "
                                  "come from riderless-controller");
    }
    riderless::plant::BusRunOptions b = o.bus_run;
    b.lockstep = mode == "lockstep";
    b.controlled = controlled;
    b.model_name = model.name();
    b.duration_s = duration;
    b.record_path = o.record;
    b.record_legs = o.record_legs;
    b.record_estimate = o.record_estimate;
    // One budget, computed once, for the bus's late rule and the link's.
    b.staleness = StalenessFrom(o);
    if (!o.link.empty()) b.link = LinkOptionsFrom(o, b.staleness);
    riderless::process::InstallShutdownHandlers();
    nlohmann::json summary = riderless::plant::RunOnBus(sim, b);
    summary["scenario"] = scenario.name;
    summary["model"] = model.name();
    summary["controlled"] = controlled;
    summary["torque_limit_Nm"] = sim.config().torque_limit;
    if (o.json) {
      std::cout << summary.dump() << std::endl;
    } else {
      std::printf("%s on %s (%s, %s): %s at t = %.2f s, |phi| max %.2f deg, final %.2f deg, "
                  "|u| max %.3f N·m, late %llu, missing %llu\n",
                  scenario.name.c_str(), model.name().c_str(), mode.c_str(),
                  summary["middleware"].get<std::string>().c_str(),
                  summary["fallen"].get<bool>() ? "FELL" : "upright", summary["t_end"].get<double>(),
                  summary["phi_max_abs_rad"].get<double>() * 180 / M_PI,
                  summary["phi_final_rad"].get<double>() * 180 / M_PI,
                  summary["u_max_abs_Nm"].get<double>(),
                  static_cast<unsigned long long>(summary["late_commands"].get<std::uint64_t>()),
                  static_cast<unsigned long long>(summary["missing_commands"].get<std::uint64_t>()));
    }
    return 0;
  }
  if (controlled) {
    if (o.gains_vector.empty()) {
      throw std::invalid_argument("scenario '" + scenario.name +
                                  "' is controlled: give --gains-vector k_phi,k_delta,"
                                  "k_phi_dot,k_delta_dot (u = K·x) or --no-controller");
    }
    source = std::make_unique<riderless::plant::FixedGainCommandSource>(ParseGains(o.gains_vector));
  } else {
    if (!o.gains_vector.empty())
      spdlog::warn("scenario '{}' runs without a controller; --gains-vector ignored", scenario.name);
    source = std::make_unique<riderless::plant::ZeroCommandSource>();
  }

  std::unique_ptr<riderless::plant::LinkCommandSource> link;
  if (!o.link.empty()) {
    link = std::make_unique<riderless::plant::LinkCommandSource>(*source, LinkOptionsFrom(o, StalenessFrom(o)), sim.period());
  }
  nlohmann::json summary = RunSimulation(
      sim, link ? static_cast<CommandSource&>(*link) : *source, duration, o.record,
      {o.record_legs ? riderless::plant::RecordColumns::kWithLegs : riderless::plant::RecordColumns::kStandard,
       o.record_estimate});
  summary["scenario"] = scenario.name;
  summary["model"] = model.name();
  summary["controlled"] = controlled;
  summary["torque_limit_Nm"] = sim.config().torque_limit;
  if (link) summary["link"] = riderless::plant::ToJson(*link);
  if (o.json) {
    std::cout << summary.dump() << "\n";
  } else {
    std::printf("%s on %s: %s at t = %.2f s, |phi| max %.2f deg, final %.2f deg, |u| max %.3f N·m, "
                "saturated %.2f s\n",
                scenario.name.c_str(), model.name().c_str(),
                summary["fallen"].get<bool>() ? "FELL" : "upright", summary["t_end"].get<double>(),
                summary["phi_max_abs_rad"].get<double>() * 180 / M_PI,
                summary["phi_final_rad"].get<double>() * 180 / M_PI,
                summary["u_max_abs_Nm"].get<double>(), summary["saturated_s"].get<double>());
  }
  return 0;
}

// The gateway to a real bicycle's board: the same bus loop, paced by the board's frames.
int RunHardware(const Options& o) {
  riderless::plant::GatewayConfig g;
  g.device = o.hardware;
  g.baud = o.baud;
  if (o.torque_limit) g.torque_limit = *o.torque_limit;
  if (o.fall_angle_deg) {
    if (!(*o.fall_angle_deg > 0 && *o.fall_angle_deg <= 90))
      throw std::invalid_argument("--fall-angle-deg: expected an angle in (0, 90] degrees");
    g.fall_angle = *o.fall_angle_deg * M_PI / 180.0;
  }
  std::optional<riderless::plant::SpeedProfile> profile;
  if (!o.speed_profile.empty()) {
    profile = riderless::plant::SpeedProfile::FromCsvFile(o.speed_profile);
    g.speed_profile = &*profile;
  }
  riderless::plant::HardwareGateway gateway(g);
  riderless::plant::BusRunOptions b = o.bus_run;
  b.controlled = !o.no_controller;
  b.model_name = o.model.value_or("paper");
  b.duration_s = o.duration.value_or(3600.0 * 24);
  b.record_path = o.record;
  b.record_legs = o.record_legs;
  b.record_estimate = o.record_estimate;
  riderless::process::InstallShutdownHandlers();
  nlohmann::json summary;
  try {
    summary = riderless::plant::RunOnHardware(gateway, b, o.hw);
  } catch (const std::exception& e) {
    // What the line carried says why (nothing, or garbage: the baud rate), also for machines.
    if (o.json) std::cout << nlohmann::json{{"error", e.what()}, {"link", gateway.ToJson()}}.dump() << std::endl;
    throw;
  }
  summary["model"] = b.model_name;
  summary["controlled"] = b.controlled;
  if (o.json) {
    std::cout << summary.dump() << std::endl;
    return 0;
  }
  const auto& link = summary["link"];
  std::printf("board %s at %d baud: %s at t = %.2f s, |phi| max %.2f deg, final %.2f deg, "
              "frames %llu, lost %llu, late %llu, errors %llu, link losses %llu, serial round "
              "trip p50 %.0f us (%.1f %% of the period)\n",
              o.hardware.c_str(), o.baud, summary["fallen"].get<bool>() ? "FELL" : "upright",
              summary["t_end"].get<double>(), summary["phi_max_abs_rad"].get<double>() * 180 / M_PI,
              summary["phi_final_rad"].get<double>() * 180 / M_PI,
              static_cast<unsigned long long>(link["frames"].get<std::uint64_t>()),
              static_cast<unsigned long long>(link["lost_frames"].get<std::uint64_t>()),
              static_cast<unsigned long long>(link["late_frames"].get<std::uint64_t>()),
              static_cast<unsigned long long>(link["errors_total"].get<std::uint64_t>()),
              static_cast<unsigned long long>(link["link_losses"].get<std::uint64_t>()),
              link["serial_round_trip_us"]["p50"].get<double>(),
              link["serial_round_trip_us"]["p50"].get<double>() / (gateway.period() * 1e4));
  return 0;
}

void AddLinkOptions(CLI::App& app, Options& o) {
  app.add_option("--link", o.link,
                 "with --scenario: the commands through a modelled link, a profile (ethernet, "
                 "wifi, wifi-congested, lte) or delay=MS,jitter=MS,loss=P,burst=N,reorder=P,"
                 "duplicate=P,rate=KBPS,seed=N, one way each (docs/latency.md)")
      ->check(CLI::Validator(riderless::plant::LinkSpecProblem, "SPEC"));
  app.add_option("--staleness-budget-ms", o.staleness_budget_ms,
                 "a command for an earlier state older than this on arrival is dropped, not "
                 "applied (the schedule's delay margin, riderless-gains check; on the bus in "
                 "whole periods, at most 310 ms)")
      ->check(CLI::Range(0.0, 310.0))
      ->capture_default_str();
  app.add_option("--gains", o.gains_path,
                 "the gain schedule the controller runs: its delay margin at the bicycle's "
                 "speed is the staleness budget (instead of --staleness-budget-ms)")
      ->check(CLI::ExistingFile);
}

}  // namespace

int main(int argc, char** argv) {
  // Freed receive buffers go back to the system, also under --rt (process/memory.h).
  riderless::process::PinMallocThresholds();
  CLI::App app{"riderless-plant: the simulated riderless bicycle (Cerone et al. 2010)", "riderless-plant"};
  app.footer("Exit status: 0 the run ended (upright or fallen: the plant reports, `riderless run` "
             "judges); 1 an error (said on stderr); 2 usage. Logs go to stderr; stdout carries the "
             "summary (one JSON object with --json).");
  Options o;
  app.add_option("--model", o.model, "paper | benchmark | bicycle parameter file (JSON)");
  auto* eig = app.add_flag("--eigenvalues", o.eigenvalues,
                           "print the open-loop eigenvalues over --speeds, weave and capsize speeds");
  app.add_option("--speeds", o.speeds, "speed range start:stop:step in m/s")->capture_default_str();
  app.add_option("--plot", o.plot, "with --eigenvalues: also draw them to this PNG (gnuplot)");
  app.add_flag("--json", o.json, "print one JSON object instead of text");
  auto* scen = app.add_option("--scenario", o.scenario,
                              "run a scenario offline: paper-uncontrolled | paper-controlled | "
                              "paper-slap | scenario file (JSON)");
  app.add_option("--gains-vector", o.gains_vector,
                 "fixed state feedback u = K·x: k_phi,k_delta,k_phi_dot,k_delta_dot");
  app.add_flag("--no-controller", o.no_controller, "run a controlled scenario with zero torque");
  app.add_option("--duration", o.duration, "override the scenario's duration, s");
  auto* record = app.add_option("--record", o.record, "write every period to this CSV file");
  app.add_flag("--record-legs", o.record_legs,
               "the record also says where each period's latency went (state out, to "
               "controller, compute, to plant; nan offline) and the period's CLOCK_MONOTONIC start")
      ->needs(record);
  app.add_flag("--record-estimate", o.record_estimate,
               "the record also has the state the controller was given beside the true one "
               "(phi_hat … v_hat: with --sensors the estimator's) and the gyro's bias, true and "
               "estimated (docs/sensors.md)")
      ->needs(record);
  auto* sensors = app.add_flag("--sensors", o.sensors,
                               "simulate a real bicycle's sensors and the host's estimator "
                               "(seeded; docs/sensors.md)");
  app.add_option("--seed", o.seed, "sensor noise seed")->capture_default_str();
  auto* speed_scale = app.add_option(
      "--speed-scale", o.speed_scale,
      "with --sensors: the wheel's true radius is the assumed one / this, so the measured speed "
      "is this many times the true one (1.1: read 10 % high)");
  speed_scale->check(CLI::Range(0.5, 2.0))->needs(sensors);
  app.add_option("--torque-limit", o.torque_limit, "actuator limit, N·m (default 1.5)");
  app.add_option("--fall-angle-deg", o.fall_angle_deg, "fall angle, degrees (default 30)");
  app.add_option("--mode", o.mode,
                 "with --scenario: realtime (10 ms timer, on the bus; the default) | lockstep "
                 "(on the bus, time advances with each command) | offline (no DDS; the default "
                 "with --gains-vector)")
      ->check(CLI::IsMember({"realtime", "lockstep", "offline"}));
  AddLinkOptions(app, o);
  riderless::bus::AddBusOptions(app, o.bus_run.bus, "plant");
  app.add_option("--bicycle-id", o.bus_run.bicycle_id, "this bicycle's id on the domain")
      ->capture_default_str();
  app.add_option("--phase-ms", o.bus_run.phase_ms,
                 "real time: start each period at k·10 ms + this on the host's monotonic clock "
                 "(bicycles of a fleet on one host take turns; `riderless run --bicycles` sets it)")
      ->check(CLI::Range(0.0, 9.999));
  app.add_option("--wait-for-controller", o.bus_run.wait_for_controller_s,
                 "bus modes: how long to wait for a controller to answer before the run, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--lockstep-timeout-ms", o.bus_run.lockstep_timeout_ms,
                 "lockstep: a command not here after this long counts as missing")
      ->check(CLI::Range(1, 60'000))
      ->capture_default_str();
  riderless::process::AddRealtimeOptions(app, o.bus_run.rt, "the real-time plant loop");
  riderless::live::AddHttpOption(app, o.bus_run.http,
                                 "/metrics (Prometheus) during bus runs and --hardware");
  auto* hw = app.add_option("--hardware", o.hardware,
                            "be the gateway to a bicycle's board on this serial device "
                            "(board/PROTOCOL.md), e.g. /dev/ttyUSB0");
  app.add_option("--baud", o.baud, "with --hardware: the serial line's baud rate")
      ->capture_default_str();
  app.add_option("--speed-profile", o.speed_profile,
                 "with --hardware: the speed from this CSV profile (t,v) instead of the board's "
                 "wheel encoder");
  app.add_option("--standstill-s", o.hw.standstill_s,
                 "with --hardware: stand still this long for the gyro bias before the run, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--connect-timeout", o.hw.connect_timeout_s,
                 "with --hardware: wait this long for the board's first frame, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  eig->excludes(scen);
  scen->excludes(eig);
  hw->excludes(eig);
  hw->excludes(scen);
  riderless::process::ParseOrExit(app, argc, argv);

  try {
    if (o.eigenvalues) return RunEigenvalues(o);
    if (!o.scenario.empty()) return RunScenario(o);
    if (!o.hardware.empty()) return RunHardware(o);
    std::cerr << "riderless-plant: choose a mode: --eigenvalues, --scenario NAME|FILE or --hardware DEVICE "
                 "(see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "riderless-plant: " << e.what() << "\n";
    return 1;
  }
}
