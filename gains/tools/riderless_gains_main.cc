// riderless-gains: look at, check and push gain schedule files.
//   riderless-gains push FILE [bus options] [--bicycle-id N]    send it to the controllers (gains_push.cc)
//   riderless-gains check FILE [--model SPEC] [--phi0-deg D] [--json]   exit 0 only if certified and proved everywhere;
//                                                     also the delay margin at each grid speed
//   riderless-gains show FILE [--plot FILE.png|svg] [--json]            a readable table, a picture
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
#include <nlohmann/json.hpp>
#include <Eigen/Eigenvalues>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/robustness.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/gains/schedule_plot.h"
#include "riderless/model/model_loader.h"
#include "gains_push.h"
#include "riderless/process/cli.h"

namespace {

using namespace riderless;

// What main runs after parsing: the chosen subcommand's action.
using Action = std::function<int()>;
using nlohmann::ordered_json;

ordered_json Ranges(const std::vector<gains::SpeedRange>& ranges) {
  ordered_json out = ordered_json::array();
  for (const auto& [lo, hi] : ranges) out.push_back({lo, hi});
  return out;
}

ordered_json Gains(const gains::RowVector4& k) { return {k(0), k(1), k(2), k(3)}; }

// check --json's "proof": what was proved between the grid points, segment by segment.
ordered_json ProofJson(const gains::ProofReport& p) {
  auto margins = [](const std::array<double, gains::kProofConditions>& m) {
    ordered_json out = ordered_json::object();
    for (int c = 0; c < gains::kProofConditions; ++c) {
      out[gains::Key(static_cast<gains::ProofCondition>(c))] = m[c];  // NaN: null
    }
    return out;
  };
  ordered_json segments = ordered_json::array();
  for (const auto& sp : p.segments) {
    ordered_json j = {{"segment", sp.segment}, {"v", {sp.v_lo, sp.v_hi}}, {"proved", sp.proved},
                      {"margin", sp.margin}, {"margins", margins(sp.margins)}, {"pieces", sp.pieces}};
    if (!sp.proved) {
      j["failed"] = sp.failed;
      j["failed_on"] = {sp.failed_lo, sp.failed_hi};
      j["failed_estimate"] = sp.failed_estimate;
    }
    segments.push_back(std::move(j));
  }
  return {{"proved", p.proved},
          {"method", p.method},
          {"against", {{"rho", p.rho}, {"decay_rate", p.decay_rate}, {"zeta", p.zeta},
                       {"disk_radius", p.disk_radius}}},
          {"segments_proved", static_cast<int>(p.segments.size()) - p.unproved_segments},
          {"segments_refined", p.refined_segments},
          {"unproved", Ranges(gains::UnprovedRanges(p))},
          {"worst_margin", {{"value", p.worst_margin}, {"segment", p.worst_segment}}},
          {"worst_margins", margins(p.worst_margins)},
          {"time_ms", {{"wall", p.time.wall_s * 1e3}, {"cpu", p.time.cpu_s * 1e3}}},
          {"segments", segments}};
}

// check --json "delay_margin": one object per grid speed; null where the figure is beyond its
// cap (named in "delay_margin_limits").
ordered_json DelayMarginJson(const std::vector<gains::DelayMarginAt>& margins) {
  ordered_json out = ordered_json::array();
  for (const auto& m : margins) {
    ordered_json e = {{"v", m.v}, {"delay_ms", nullptr}, {"lost_periods", nullptr}};
    if (m.delay_ms) e["delay_ms"] = *m.delay_ms;
    if (m.lost_periods) e["lost_periods"] = *m.lost_periods;
    out.push_back(e);
  }
  return out;
}

ordered_json DelayMarginLimitsJson(const gains::DelayMarginOptions& o) {
  return {{"period_ms", o.period_s * 1e3},
          {"max_delay_ms", o.max_delay_s * 1e3},
          {"resolution_ms", o.resolution_s * 1e3},
          {"phi0_deg", o.phi0_deg},
          {"fall_roll_deg", o.fall_roll_deg},
          {"recovered_fraction", o.recovered_fraction},
          {"recovery_time_s", o.recovery_time_s},
          {"max_lost_periods", o.max_lost_periods}};
}

// check --json: the report's figures (the per-speed samples only where they fail).
ordered_json CheckJson(const std::string& file, const gains::GainSchedule& s, const gains::CheckReport& r) {
  ordered_json failing = ordered_json::array();
  for (const auto& x : r.samples) {
    if (x.passed()) continue;
    failing.push_back({{"v", x.v}, {"min_damping", x.min_damping}, {"max_abs_lambda", x.max_abs_lambda},
                       {"rate_max_eig", x.rate_max_eig}, {"in_region", x.in_region}, {"rate_ok", x.rate_ok}});
  }
  ordered_json j = {{"file", file},
          {"schedule_id", s.schedule_id},
          {"model", s.model.name()},
          {"passed", r.passed},
          {"region", {{"zeta", r.zeta}, {"disk_radius", r.disk_radius}, {"rho", r.rho}}},
          {"certified", {r.certified.first, r.certified.second}},
          {"file_certified_range", {s.certified_range[0], s.certified_range[1]}},
          {"failing", Ranges(r.failing)},
          {"worst_damping", {{"value", r.worst_damping}, {"v", r.worst_damping_v}}},
          {"max_abs_lambda", {{"value", r.max_abs_lambda}, {"v", r.max_abs_lambda_v}}},
          {"max_real_part", {{"value", r.max_real_part}, {"v", r.max_real_part_v}}},
          {"rate", {{"ok", r.rate_ok}, {"max_eig", r.max_rate_eig}, {"v", r.max_rate_eig_v}}},
          {"torque",
           {{"phi0_deg", r.phi0_deg}, {"initial", r.initial_torque}, {"initial_v", r.initial_torque_v},
            {"simulated_peak", r.simulated_peak_torque}, {"simulated_peak_v", r.simulated_peak_v},
            {"lyapunov_bound", r.lyapunov_torque_bound}, {"actuator_limit", r.actuator_limit},
            {"within_limit", Ranges(r.torque_within_limit)}}},
          {"weak_control", Ranges(r.weak_control)},
          {"failing_samples", failing},
          {"proof", ProofJson(r.proof)},
          {"delay_margin", DelayMarginJson(r.delay_margin)},
          {"delay_margin_limits", DelayMarginLimitsJson(r.delay_margin_options)}};
  if (r.design_delay_ms > 0) {  // issue 26: judged by the sampled loop at every delay in [0, D]
    j["designed_for_delay"] = {{"delay_ms", r.design_delay_ms},
                               {"held_inputs", s.held.front().size()},
                               {"max_spectral_radius", r.max_delayed_radius},
                               {"v", r.max_delayed_radius_v}};
  }
  return j;
}

// check --proof-only: the proof alone, as text or {"file", "schedule_id", "proof"}.
int ProofOnly(const std::string& file, const gains::GainSchedule& s, const model::LpvModel& bicycle,
              const gains::ProofOptions& options, bool json) {
  const gains::ProofReport p = gains::ProveSchedule(s, bicycle, options);
  if (json) {
    const ordered_json j = {{"file", file}, {"schedule_id", s.schedule_id}, {"proof", ProofJson(p)}};
    std::cout << j.dump() << std::endl;
  } else {
    std::cout << file << ": schedule " << s.schedule_id << ", " << s.speeds.size() - 1 << " segments\n"
              << gains::FormatProofReport(p)
              << (p.proved ? "PROVED on every segment\n" : "NOT PROVED on every segment\n");
  }
  return p.proved ? 0 : 1;
}

void AddCheckCommand(CLI::App& app, Action* action) {
  auto* cmd = app.add_subcommand(
      "check", "check a schedule's closed loop on a 10x finer grid, and prove its design conditions between the grid points");
  struct Args {
    std::string file, model;
    gains::CheckOptions options;
    bool per_speed = false;
    bool json = false;
    bool proof_only = false;
  };
  auto args = std::make_shared<Args>();
  // The delay margin is part of what `check` tells a person (issue 26): always computed here.
  args->options.delay_margin = true;
  cmd->add_option("FILE", args->file, "gain schedule file")->required();
  cmd->add_flag("--proof-only", args->proof_only,
                "only the proof between the grid points (no fine grid, no simulations): to time "
                "it, or to check a large schedule quickly; exit 0 if every segment is proved");
  cmd->add_option("--model", args->model,
                  "check on this bicycle (paper | benchmark | FILE); default: the schedule's own");
  cmd->add_option("--phi0-deg", args->options.phi0_deg, "initial roll for the torque figures, deg")
      ->capture_default_str();
  cmd->add_option("--points-per-interval", args->options.points_per_interval,
                  "fine points per design interval (>= 10)")
      ->check(CLI::Range(10, 10000))
      ->capture_default_str();
  cmd->add_option("--min-halvings", args->options.proof.min_halvings,
                  "halve every segment at least this often in the proof: tighter margins, 2^k the time")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  cmd->add_flag("--per-speed", args->per_speed, "list every failing fine speed");
  cmd->add_flag("--json", args->json, "print the check as one JSON object instead of text");
  cmd->footer("Exit status: 0 inside the region at every fine speed and proved on every segment; 1 the check or the proof fails somewhere; 2 usage or a rejected file.");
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
        if (!bicycle.SameAs(s.model, 1e-9) && !args->json) {
          std::cout << "NOTE: the schedule was designed for model '" << s.model.name()
                    << "'; checking it on '" << bicycle.name() << "', which differs\n";
        }
      }
      if (args->proof_only) return ProofOnly(args->file, s, bicycle, args->options.proof, args->json);
      const gains::CheckReport r = gains::CheckSchedule(s, bicycle, args->options);
      // Issue 29's figures are of the law u = K x; a design for a delay's loop carries the
      // commands in flight, which they do not model.
      const bool held = !s.held.empty();
      const gains::RobustnessReport robust = held ? gains::RobustnessReport{} : gains::ComputeRobustness(s, bicycle);
      const char* kNoRobustness = "not computed for a design for a delay (the figures are of u = K x)";
      if (args->json) {
        auto j = CheckJson(args->file, s, r);
        j["checked_on_model"] = bicycle.name();
        j["robustness"] = held ? ordered_json{{"skipped", kNoRobustness}} : gains::RobustnessToJson(robust);
        std::cout << j.dump() << std::endl;
        return r.passed ? 0 : 1;
      }
      std::cout << args->file << ": schedule " << s.schedule_id << " for model '" << s.model.name()
                << "', " << s.speeds.size() << " grid speeds, interpolation "
                << gains::ToString(s.interpolation) << ", file's certified range ["
                << s.certified_range[0] << ", " << s.certified_range[1] << "] m/s\n";
      std::cout << gains::FormatCheckReport(r, args->per_speed)
                << (held ? std::string("robustness            ") + kNoRobustness + "\n"
                         : gains::FormatRobustness(robust));
      if (r.passed && held) {
        std::cout << "PASS: stable at every delay in [0, " << r.design_delay_ms
                  << "] ms at every checked speed (sampled, 1 ms and 1/10 of a grid interval apart)\n";
        return 0;
      }
      if (r.passed) {
        std::cout << "PASS: the whole range is inside the design region, proved on every segment\n";
        return 0;
      }
      if (!r.failing.empty()) {
        std::cout << "FAIL: outside the design region at " << gains::FormatRanges(r.failing) << "\n";
      }
      if (!r.unproved.empty()) {
        std::cout << "FAIL: not proved between the grid points on " << gains::FormatRanges(r.unproved)
                  << " (the NOT PROVED lines name each segment and the condition)\n";
      }
      return 1;
    };
  });
}

// One row of `show`: K at a grid speed and the closed loop's worst damping and largest |λ|.
struct ShowRow {
  double v, zeta, mag;
  gains::RowVector4 K;
};

ShowRow RowAt(const gains::GainSchedule& s, std::size_t j) {
  const Eigen::Matrix4d acl = s.model.A(s.speeds[j]) + s.model.B() * s.K[j];
  Eigen::EigenSolver<Eigen::Matrix4d> es(acl, false);
  double zeta = 1.0, mag = 0.0;
  for (int i = 0; i < 4; ++i) {
    const auto l = es.eigenvalues()(i);
    zeta = std::min(zeta, -l.real() / std::abs(l));
    mag = std::max(mag, std::abs(l));
  }
  return {s.speeds[j], zeta, mag, s.K[j]};
}

ordered_json ShowJson(const gains::GainSchedule& s, int every) {
  const auto& d = s.design;
  ordered_json rows = ordered_json::array();
  for (std::size_t j = 0; j < s.speeds.size(); j += static_cast<std::size_t>(every)) {
    const ShowRow r = RowAt(s, j);
    rows.push_back({{"v", r.v}, {"K", Gains(r.K)}, {"min_damping", r.zeta}, {"max_abs_lambda", r.mag}});
  }
  return {{"schedule_id", s.schedule_id},
          {"label", s.label},
          {"model", {{"name", s.model.name()}, {"source", s.model.source()}}},
          {"design",
           {{"v_min", d.v_min}, {"v_max", d.v_max}, {"grid_intervals", d.grid_intervals}, {"rho", d.rho},
            {"zeta", d.zeta}, {"omega_n", d.omega_n}, {"disk_radius", d.disk_radius},
            {"actuator_limit", d.actuator_limit}, {"solver", d.solver}, {"status", d.status},
            {"iterations", d.iterations}, {"solve_time_s", d.solve_time_s}, {"refinements", d.refinements},
            {"objective", d.objective}}},
          {"interpolation", gains::ToString(s.interpolation)},
          {"certified_range", {s.certified_range[0], s.certified_range[1]}},
          {"grid", rows}};
}

void AddShowCommand(CLI::App& app, Action* action) {
  auto* cmd = app.add_subcommand("show", "print a schedule as a readable table, or draw it");
  struct Args {
    std::string file, plot;
    int every = 1;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("FILE", args->file, "gain schedule file")->required();
  cmd->add_option("--every", args->every, "print every n-th grid speed")->check(CLI::Range(1, 1000000));
  cmd->add_option("--plot", args->plot,
                  "also draw it to FILE.png or FILE.svg: K(v) (cf. Figs. 12, 16), the closed-loop poles "
                  "over v in the design region (cf. Fig. 5), worst damping and largest |λ| against ζ and r, "
                  "the delay margin and the lost commands recovered from against v");
  cmd->add_flag("--json", args->json, "print the schedule's design and grid as one JSON object instead of text");
  cmd->footer("Exit status: 0 shown (and drawn); 1 the picture failed (gnuplot); 2 usage or a rejected file.");
  cmd->callback([args, action] {
    *action = [args]() -> int {
      gains::GainSchedule s;
      try {
        s = gains::ParseGainScheduleFile(args->file);
      } catch (const std::exception& e) {
        std::cerr << "riderless-gains show: rejected: " << e.what() << "\n";
        return 2;
      }
      if (!args->plot.empty()) {
        try {
          gains::CheckOptions with_margin;
          with_margin.delay_margin = true;  // the picture's fifth panel (issue 26)
          gains::PlotSchedule(s, gains::CheckSchedule(s, s.model, with_margin), args->plot);
        } catch (const std::invalid_argument& e) {
          std::cerr << "riderless-gains show: " << e.what() << "\n";
          return 2;
        } catch (const std::exception& e) {
          std::cerr << "riderless-gains show: " << e.what() << "\n";
          return 1;
        }
      }
      if (args->json) {
        auto j = ShowJson(s, args->every);
        if (!args->plot.empty()) j["plot"] = args->plot;
        std::cout << j.dump() << std::endl;
        return 0;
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
      for (size_t j = 0; j < s.speeds.size(); j += static_cast<size_t>(args->every)) {
        const ShowRow r = RowAt(s, j);
        std::cout << std::setprecision(3) << std::setw(9) << r.v << std::setprecision(3)
                  << std::setw(15) << r.K(0) << std::setw(11) << r.K(1) << std::setw(17)
                  << r.K(2) << std::setw(16) << r.K(3) << std::setw(13) << r.zeta
                  << std::setw(14) << r.mag << "\n";
      }
      if (!args->plot.empty()) std::cout << "\ndrew " << args->plot << "\n";
      return 0;
    };
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"riderless-gains: show and check gain schedule files", "riderless-gains"};
  app.footer("Exit status: see each subcommand's --help (0 ok; 1 the check fails or a push is "
             "rejected; 2 usage or a rejected file; 3 no acknowledgement of a push).");
  app.require_subcommand(1);
  Action action;
  AddCheckCommand(app, &action);
  AddShowCommand(app, &action);
  riderless::gains_tool::AddPushCommand(app, &action);
  riderless::process::ParseOrExit(app, argc, argv);
  return action ? action() : 2;
}
