// riderless-controller: gain-scheduled state feedback, u = K(v)·x, every state sample.

#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "controller_node.h"
#include "riderless/model/model_loader.h"
#include "riderless/process/cli.h"

int main(int argc, char** argv) {
  return riderless::process::RunMain("riderless-controller", [&] {
    using namespace riderless;
    CLI::App app{
        "riderless-controller: each State in, one Command out: u = K(v)·x from the gain "
        "schedule, saturated at the actuator limit. New schedules are taken live from the "
        "watched --gains file and from pushes on riderless/gains (riderless-gains push).",
        "riderless-controller"};
    controller::ControllerOptions o;
    o.gains_path = RIDERLESS_DEFAULT_GAINS;
    std::string model_spec = "paper";
    bus::AddBusOptions(app, o.bus, "controller");
    app.add_option("--gains", o.gains_path, "gain schedule file (riderless.gain-schedule/1)")
        ->capture_default_str();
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
    process::AddRealtimeOptions(app, o.rt, "the control loop");
    app.add_flag("--json", o.json, "print the end-of-run summary as one JSON object on stdout");
    process::ParseOrExit(app, argc, argv);
    spdlog::set_default_logger(spdlog::stderr_color_mt("controller"));
    spdlog::set_pattern("[%H:%M:%S.%e] [controller] [%^%l%$] %v");

    controller::ScheduleLoader loader(model::LoadModel(model_spec));
    controller::ControllerNode node(o, std::move(loader));
    const int rc = node.Run();
    if (o.json) std::cout << node.Summary().dump() << std::endl;
    return rc;
  });
}
