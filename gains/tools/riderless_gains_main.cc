// riderless-gains: look at, check and push gain schedule files.
//   riderless-gains push FILE [bus options] [--bicycle-id N]    send it to the controllers (gains_push.cc)
//   riderless-gains check FILE [--model SPEC] [--phi0-deg D]   exit 0 only if certified everywhere
//   riderless-gains show FILE                                   a readable table
// Each subcommand is one Add*Command function below, so more (e.g. `push`) slot in the same
// way. Exit codes: 0 ok; 1 the check fails; 2 bad options or a rejected file.

#include <cmath>
#include <complex>
#include <functional>
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Eigenvalues>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/model/model_loader.h"
#include "gains_push.h"
#include "riderless/process/cli.h"

namespace {

using namespace riderless;

// What main runs after parsing: the chosen subcommand's action.
using Action = std::function<int()>;

void AddCheckCommand(CLI::App& app, Action* action) {
  auto* cmd = app.add_subcommand("check", "check a schedule's closed loop on a 10x finer grid");
  struct Args {
    std::string file, model;
    gains::CheckOptions options;
    bool per_speed = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("FILE", args->file, "gain schedule file")->required();
  cmd->add_option("--model", args->model,
                  "check on this bicycle (paper | benchmark | FILE); default: the schedule's own");
  cmd->add_option("--phi0-deg", args->options.phi0_deg, "initial roll for the torque figures, deg")
      ->capture_default_str();
  cmd->add_option("--points-per-interval", args->options.points_per_interval,
                  "fine points per design interval (>= 10)")
      ->check(CLI::Range(10, 10000))
      ->capture_default_str();
  cmd->add_flag("--per-speed", args->per_speed, "list every failing fine speed");
  cmd->callback([args, action] {
    *action = [args]() -> int {
      gains::GainSchedule s;
      try {
        s = gains::ParseGainScheduleFile(args->file);
      } catch (const std::exception& e) {
        std::cerr << "riderless-gains check: rejected: " << e.what() << "\n";
        return 2;
      }
      model::LpvModel bicycle = s.model;
      if (!args->model.empty()) {
        try {
          bicycle = model::LoadModel(args->model);
        } catch (const std::exception& e) {
          std::cerr << "riderless-gains check: --model: " << e.what() << "\n";
          return 2;
        }
        if (!bicycle.SameAs(s.model, 1e-9)) {
          std::cout << "NOTE: the schedule was designed for model '" << s.model.name()
                    << "'; checking it on '" << bicycle.name() << "', which differs\n";
        }
      }
      const gains::CheckReport r = gains::CheckSchedule(s, bicycle, args->options);
      std::cout << args->file << ": schedule " << s.schedule_id << " for model '" << s.model.name()
                << "', " << s.speeds.size() << " grid speeds, interpolation "
                << gains::ToString(s.interpolation) << ", file's certified range ["
                << s.certified_range[0] << ", " << s.certified_range[1] << "] m/s\n";
      std::cout << gains::FormatCheckReport(r, args->per_speed);
      if (r.passed) {
        std::cout << "PASS: the whole range is inside the design region\n";
        return 0;
      }
      std::cout << "FAIL: outside the design region at " << gains::FormatRanges(r.failing) << "\n";
      return 1;
    };
  });
}

void AddShowCommand(CLI::App& app, Action* action) {
  auto* cmd = app.add_subcommand("show", "print a schedule as a readable table");
  auto file = std::make_shared<std::string>();
  auto every = std::make_shared<int>(1);
  cmd->add_option("FILE", *file, "gain schedule file")->required();
  cmd->add_option("--every", *every, "print every n-th grid speed")->check(CLI::Range(1, 1000000));
  cmd->callback([file, every, action] {
    *action = [file, every]() -> int {
      gains::GainSchedule s;
      try {
        s = gains::ParseGainScheduleFile(*file);
      } catch (const std::exception& e) {
        std::cerr << "riderless-gains show: rejected: " << e.what() << "\n";
        return 2;
      }
      const auto& d = s.design;
      std::cout << "schedule    " << s.schedule_id << " (label '" << s.label << "')\n"
                << "model       " << s.model.name() << " (" << s.model.source() << ")\n"
                << "design      v in [" << d.v_min << ", " << d.v_max << "] m/s, N = "
                << d.grid_intervals << ", rho = " << d.rho << " m/s^2, zeta = " << d.zeta
                << ", omega_n = " << d.omega_n << " rad/s, disk radius " << d.disk_radius
                << " rad/s, actuator limit " << d.actuator_limit << " N·m\n"
                << "solver      " << d.solver << ": " << d.status << ", " << d.iterations
                << " iterations, " << d.solve_time_s << " s, " << d.refinements
                << " refinement round(s)\n"
                << "objective   " << d.objective << "\n"
                << "grid        " << s.speeds.size() << " speeds, interpolation "
                << gains::ToString(s.interpolation) << ", certified [" << s.certified_range[0]
                << ", " << s.certified_range[1] << "] m/s\n\n";
      std::cout << "  v [m/s]  k_phi [N·m/rad]  k_delta  k_phidot [N·m·s/rad]  k_deltadot   "
                   "min damping  max |lambda|\n";
      std::cout << std::fixed;
      for (size_t j = 0; j < s.speeds.size(); j += static_cast<size_t>(*every)) {
        const Eigen::Matrix4d acl = s.model.A(s.speeds[j]) + s.model.B() * s.K[j];
        Eigen::EigenSolver<Eigen::Matrix4d> es(acl, false);
        double zeta = 1.0, mag = 0.0;
        for (int i = 0; i < 4; ++i) {
          const auto l = es.eigenvalues()(i);
          zeta = std::min(zeta, -l.real() / std::abs(l));
          mag = std::max(mag, std::abs(l));
        }
        std::cout << std::setprecision(3) << std::setw(9) << s.speeds[j] << std::setprecision(3)
                  << std::setw(15) << s.K[j](0) << std::setw(11) << s.K[j](1) << std::setw(17)
                  << s.K[j](2) << std::setw(16) << s.K[j](3) << std::setw(13) << zeta
                  << std::setw(14) << mag << "\n";
      }
      return 0;
    };
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"riderless-gains: show and check gain schedule files"};
  app.require_subcommand(1);
  Action action;
  AddCheckCommand(app, &action);
  AddShowCommand(app, &action);
  riderless::gains_tool::AddPushCommand(app, &action);
  riderless::process::ParseOrExit(app, argc, argv);
  return action ? action() : 2;
}
