// riderless-controller: gain-scheduled state feedback, u = K(v)·x, every state sample.

#include <iostream>

#include <CLI/CLI.hpp>

#include "controller_node.h"
#include "riderless/live/http_server.h"
#include "riderless/model/model_loader.h"
#include "riderless/process/cli.h"
#include "riderless/process/data_dir.h"
#include "riderless/process/memory.h"

int main(int argc, char** argv) {
  // Freed receive buffers go back to the system, also under --rt (process/memory.h).
  riderless::process::PinMallocThresholds();
  return riderless::process::RunMain("riderless-controller", [&] {
    using namespace riderless;
    CLI::App app{
        "riderless-controller: each State in, one Command out: u = K(v)·x from the gain "
        "schedule, saturated at the actuator limit. New schedules are taken live from the "
        "watched --gains file and from pushes on riderless/gains (riderless-gains push).",
        "riderless-controller"};
    app.footer("Exit status: 0 stopped (SIGINT/SIGTERM or --duration); 1 an error (said on stderr); "
               "2 usage or a --gains file that is refused at start.");
    controller::ControllerOptions o;
    std::string model_spec = "paper";
    bus::AddBusOptions(app, o.bus, "controller");
    app.add_option("--gains", o.gains_path,
                   "gain schedule file (riderless.gain-schedule/1; default: the shipped "
                   "gains/schedules/paper-prototype.json of the data folder)");
    app.add_option("--model", model_spec,
                   "the bicycle the controller is for: paper | benchmark | FILE; schedules "
                   "for another one are refused")
        ->capture_default_str();
    app.add_option("--bicycle-id", o.bicycle_id, "which bicycle on the domain to control")
        ->capture_default_str();
    app.add_flag("!--no-watch", o.watch_file, "do not watch the --gains file for replacement");
    app.add_option("--failsafe-periods", o.failsafe_periods,
                   "periods without a valid state before torque is forced to zero")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    app.add_option("--blend-periods", o.blend_periods,
                   "periods over which a new schedule's gain is blended in (0: switch at once)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    app.add_option("--duration", o.duration_s, "stop after this many seconds (0: on SIGINT)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--inject-delay-us", o.inject_delay_us,
                   "test aid: hold each command back this long (to exercise deadline alarms)")
        ->check(CLI::Range(0, 1'000'000));
    app.add_flag("--predict", o.predict,
                 "act on the state predicted, with the schedule's model, for when the command "
                 "will act: the command latency the plant reports (median of the last 15), "
                 "the torques already sent holding until then (docs/latency.md)");
    bool standby = false;
    auto* strength = app.add_option(
        "--strength", o.ownership_strength,
        "DDS OWNERSHIP_STRENGTH of this controller's commands: of several controllers for one "
        "bicycle the plant takes the strongest alive one's (docs/failover.md)");
    strength->capture_default_str();
    app.add_flag("--standby", standby,
                 "hot standby: compute every period like the primary, with strength " +
                     std::to_string(controller::kStandbyStrength) +
                     " (below the primary's default " +
                     std::to_string(controller::kPrimaryStrength) +
                     "), so the plant takes over these commands when the primary stops")
        ->excludes(strength);
    process::AddRealtimeOptions(app, o.rt, "the control loop");
    app.add_flag("--json", o.json, "print the end-of-run summary as one JSON object on stdout");
    live::AddHttpOption(app, o.http, "/metrics (Prometheus)");
    process::ParseOrExit(app, argc, argv);
    if (o.gains_path.empty()) o.gains_path = process::DataFile("gains/schedules/paper-prototype.json");
    if (standby) o.ownership_strength = controller::kStandbyStrength;

    controller::ScheduleLoader loader(model::LoadModel(model_spec));
    controller::ControllerNode node(o, std::move(loader));
    const int rc = node.Run();
    if (o.json) std::cout << node.Summary().dump() << std::endl;
    return rc;
  });
}
