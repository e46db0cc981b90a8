// riderless-board-emulator: a bicycle's board, emulated, on a pseudo-terminal. The scenario's
// simulated bicycle behind the board link (board/PROTOCOL.md) with the prototype's sensor
// chain on the board's side (raw gyro, pot, pendulum and encoder readings with their noise),
// the motor with its watchdog, and faults on demand. Prints a JSON summary on stdout.

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "board_emulator.h"
#include "riderless/model/model_loader.h"
#include "riderless/plant/scenario.h"
#include "riderless/process/cli.h"
#include "riderless/process/realtime.h"
#include "riderless/process/shutdown.h"

int main(int argc, char** argv) {
  CLI::App app{"riderless-board-emulator: a riderless bicycle's board on a pseudo-terminal"};
  app.footer("Exit status: 0 the run ended (upright or fallen: the summary says which); 1 no host "
             "said READY in time, or an error (said on stderr); 2 usage. Logs go to stderr; "
             "stdout carries the summary (one JSON object).");
  riderless::plant::EmulatorOptions o;
  std::string scenario_spec;
  std::optional<std::string> model_spec;
  std::optional<double> duration;
  std::uint64_t seed = 1;
  double speed_scale = 1.0;
  app.add_option("--pty", o.link, "put a symlink to the board's pty here (e.g. /tmp/board)")->required();
  app.add_option("--scenario", scenario_spec,
                 "paper-uncontrolled | paper-controlled | paper-slap | scenario file (JSON)")
      ->required();
  app.add_option("--model", model_spec, "paper | benchmark | bicycle parameter file");
  app.add_option("--duration", duration, "override the scenario's duration, s");
  app.add_option("--baud", o.baud, "the board's UART baud rate (a host at another rate reads garbage)")
      ->capture_default_str();
  app.add_option("--seed", seed, "sensor noise and fault injection seed")->capture_default_str();
  app.add_option("--corrupt-rate", o.corrupt_rate, "probability per byte, both ways, of a flipped bit")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--drop-rate", o.drop_rate, "probability per sensor frame of not sending it")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--stall-ms", o.stall_ms, "the firmware hangs this long (no frames, no commands)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stall-at", o.stall_at_s, "... at this run time, s (default 2 with --stall-ms)");
  app.add_option("--unplug-ms", o.unplug_ms, "the cable is pulled for this long, then a new pty is linked")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--unplug-at", o.unplug_at_s, "... at this run time, s (default 2 with --unplug-ms)");
  app.add_option("--hold-s", o.hold_s, "the bicycle is held still this long after the host is READY")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--wait-host-s", o.wait_host_s, "give up if no host is READY by then, s")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--protocol", o.protocol,
                 "the board's protocol version: 2 (with the lateral accelerometer) or 1 (without)")
      ->check(CLI::Range(1, 2))->capture_default_str();
  app.add_option("--speed-scale", speed_scale,
                 "the wheel's true radius is the calibration's / this: the host reads the speed "
                 "this many times too high (1.1: 10 % high)")
      ->check(CLI::Range(0.5, 2.0))->capture_default_str();
  riderless::process::RealtimeRequest rt;
  riderless::process::AddRealtimeOptions(app, rt, "the board's loop (a board's firmware runs alone)");
  riderless::process::ParseOrExit(app, argc, argv);
  if (o.stall_ms > 0 && o.stall_at_s < 0) o.stall_at_s = 2.0;
  if (o.unplug_ms > 0 && o.unplug_at_s < 0) o.unplug_at_s = 2.0;
  o.seed = seed;

  return riderless::process::RunMain("riderless-board-emulator", [&] {
    riderless::plant::Scenario scenario = riderless::plant::LoadScenario(scenario_spec);
    const auto model = riderless::model::LoadModel(model_spec.value_or(scenario.model.value_or("paper")));
    o.duration_s = duration.value_or(scenario.duration);
    riderless::plant::BicycleSimulator sim = riderless::plant::MakeSimulator(scenario, model);
    riderless::plant::SensorConfig noise;  // the simulator's sensor chain's noise model
    noise.enabled = true;
    noise.seed = seed;
    noise.speed_scale = speed_scale;
    riderless::process::InstallShutdownHandlers();
    riderless::plant::BoardEmulator board(sim, noise, o);
    const nlohmann::json granted = riderless::process::EnterRealtime(rt);
    std::fprintf(stderr, "riderless-board-emulator: board at %s, %d baud, scenario %s; waiting for a host\n",
                 o.link.c_str(), o.baud, scenario.name.c_str());
    nlohmann::json summary = board.Run();
    summary["scenario"] = scenario.name;
    summary["model"] = model.name();
    summary["rt"] = granted;
    summary["protocol"] = o.protocol;
    summary["speed_scale"] = speed_scale;
    std::cout << summary.dump() << std::endl;
    std::fprintf(stderr,
                 "riderless-board-emulator: %s: %s at t = %.2f s, phi final %.2f deg, frames %llu, "
                 "watchdog trips %llu, rx errors %llu\n",
                 scenario.name.c_str(), summary["fallen"].get<bool>() ? "FELL" : "upright",
                 summary["t_end"].get<double>(), summary["phi_final_deg"].get<double>(),
                 static_cast<unsigned long long>(summary["frames_sent"].get<std::uint64_t>()),
                 static_cast<unsigned long long>(summary["watchdog_trips"].get<std::uint64_t>()),
                 static_cast<unsigned long long>(summary["rx_errors"].get<std::uint64_t>()));
    if (!summary["released"].get<bool>()) {
      std::fprintf(stderr,
                   "riderless-board-emulator: no host said READY within %.0f s (%llu frames "
                   "at a host's other baud rate, %llu host frames refused)\n",
                   o.wait_host_s,
                   static_cast<unsigned long long>(summary["baud_mismatch_frames"].get<std::uint64_t>()),
                   static_cast<unsigned long long>(summary["rx_errors"].get<std::uint64_t>()));
      return 1;
    }
    return 0;
  });
}
