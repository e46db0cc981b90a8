// riderless-synth: designs a gain schedule with the paper's gridded LMIs (7)–(10) on a real
// SDP solver, checks it on a 10x finer grid (refining where it fails) and writes it
// atomically. Exit codes: 0 written and certified on the whole range; 3 written, but
// certified only on part of the range (the check names the rest); 1 infeasible or the
// solver failed (nothing written); 2 bad options.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"
#include "riderless/gains/held_input_design.h"
#include "riderless/gains/lmi_synthesis.h"
#include "riderless/model/model_box.h"
#include "riderless/model/model_loader.h"
#include "riderless/process/cli.h"

namespace {

using namespace riderless;

int Usage(const std::string& message) {
  std::cerr << "riderless-synth: " << message << "\n";
  return 2;
}

nlohmann::ordered_json Ms(const gains::StepTime& t) {
  auto ms = [](double s) { return std::round(s * 1e6) / 1e3; };
  return {{"wall", ms(t.wall_s)}, {"cpu", ms(t.cpu_s)}};
}

// The --json report: the result and where the time went (ms of wall and of process CPU),
// per round and in all.
nlohmann::ordered_json JsonReport(const gains::SynthesisResult& r, const std::string& out,
                                  const gains::StepTime& load, const gains::StepTime& write,
                                  const gains::StepTime& total) {
  nlohmann::ordered_json rounds = nlohmann::ordered_json::array();
  gains::StepTime build, setup, solve, verify, extract, check;
  for (const auto& s : r.solves) {
    rounds.push_back({{"grid_points", s.grid_points},
                      {"unknowns", s.unknowns},
                      {"blocks", s.blocks},
                      {"solver", s.solver},
                      {"status", gains::ToString(s.solution.status)},
                      {"native_status", s.solution.native_status},
                      {"iterations", s.solution.iterations},
                      {"primal_objective", s.solution.primal_objective},
                      {"worst_block_violation", s.worst_block_violation},
                      {"steps_ms",
                       {{"build", Ms(s.build)},
                        {"solver_setup", Ms(s.solution.setup)},
                        {"solve", Ms(s.solution.iterate)},
                        {"verify", Ms(s.verify)},
                        {"extract", Ms(s.extract)},
                        {"check", Ms(s.check)}}}});
    build += s.build;
    setup += s.solution.setup;
    solve += s.solution.iterate;
    verify += s.verify;
    extract += s.extract;
    check += s.check;
  }
  return {{"out", out},
          {"schedule_id", r.schedule.schedule_id},
          {"certified_range", r.schedule.certified_range},
          {"passed", r.check.passed},
          {"solver", r.solves.back().solver},
          {"rounds", rounds},
          {"steps_ms",
           {{"load_model", Ms(load)},
            {"build", Ms(build)},
            {"solver_setup", Ms(setup)},
            {"solve", Ms(solve)},
            {"verify", Ms(verify)},
            {"extract", Ms(extract)},
            {"check", Ms(check)},
            {"write", Ms(write)},
            {"total", Ms(total)}}}};
}

// What the command line sets: the synthesis options and what the tool does around them.
struct CommandLine {
  gains::SynthesisOptions o;
  std::string model_spec = "paper";
  std::string model_box;
  std::string out;
  std::string write_sdpa;
  double disk_radius = 0.0;
  bool quiet = false;
  bool one_sided = false;
  bool grid_points_only = false;
  bool json = false;
  bool no_cost = false;
  double delay_ms = 0.0;       ///< --delay-ms: a design for a command delay (issue 26)
  double delay_step_ms = 5.0;
  bool grid_given = false;
  bool decay_given = false;
};

// Declares every option on `app`, bound to the fields of `c` (which must outlive the parse);
// the defaults shown by --help are those of CommandLine and SynthesisOptions.
void DeclareOptions(CLI::App& app, CommandLine* c) {
  app.footer("Exit status: 0 written and certified on the whole range; 3 written, but certified "
             "only on part of it (the check names the rest); 1 infeasible or the solver failed "
             "(nothing written); 2 usage.");
  gains::SynthesisOptions& o = c->o;
  app.add_option("--model", c->model_spec, "paper | benchmark | bicycle parameter FILE")
      ->capture_default_str();
  app.add_option("--v-min", o.v_min, "lowest design speed, m/s")->capture_default_str();
  app.add_option("--v-max", o.v_max, "highest design speed (the paper's gamma), m/s")
      ->capture_default_str();
  app.add_option("--grid", o.grid_intervals, "N: grid intervals (N+1 speeds)")->capture_default_str();
  app.add_option("--rho", o.rho, "bound on |dv/dt|, m/s^2")->capture_default_str();
  app.add_option("--zeta", o.zeta, "minimum closed-loop damping ratio")->capture_default_str();
  app.add_option("--omega-n", o.omega_n,
                 "the paper's omega_n, rad/s; disk radius = omega_n/sqrt(1-zeta^2)")
      ->capture_default_str();
  app.add_option("--disk-radius", c->disk_radius,
                 "override the pole-disk radius, rad/s (default: from --omega-n and --zeta)");
  app.add_option("--actuator-limit", o.actuator_limit, "steering torque limit, N·m")
      ->capture_default_str();
  app.add_option("--solver", o.solver, "csdp | sdpa | dsdp")
      ->check(CLI::IsMember({"csdp", "sdpa", "dsdp"}))
      ->capture_default_str();
  app.add_option("--margin", o.margin, "epsilon of the strict LMIs (with Y >= I)")
      ->capture_default_str();
  app.add_option("--y-max", o.y_max, "Y <= y_max I in the scaled state (bounds cond(Y)); 0: none")
      ->capture_default_str();
  app.add_option("--decay-rate", o.decay_rate,
                 "alpha: guaranteed decay rate in the rate LMIs (8), 1/s")
      ->capture_default_str();
  app.add_option("--speed-error", o.speed_error,
                 "epsilon: robust to a speed read r·v, |r - 1| <= epsilon (a wheel-radius error): "
                 "the rate LMIs (8) at every true speed that reads as the grid speed")
      ->check(CLI::Range(0.0, 0.49))
      ->capture_default_str();
  app.add_option("--model-box", c->model_box,
                 "robust to model errors: TERM=W,... with TERM gravity (A0's lower-left), damping "
                 "(A1's lower-right), stiffness (A2's lower-left) or input (B), each scaled by a "
                 "factor in [1-W, 1+W]: the rate LMIs (8) at every corner of the box");
  app.add_flag("--no-robustness-cost", c->no_cost,
               "with --speed-error or --model-box, do not solve the nominal design beside it to "
               "print what the robustness costs in gain (halves the time)");
  app.add_option("--trace-weight", o.trace_weight, "mu of the objective's trace term")
      ->capture_default_str();
  app.add_flag("--one-sided-rate", c->one_sided,
               "impose (8) with forward differences only, as the paper (cheaper)");
  app.add_flag("--grid-points-only", c->grid_points_only,
               "impose (8)-(10) at the grid points only, as the paper (not on each segment's "
               "Bernstein coefficients; the segment proof then usually fails between them)");
  app.add_option("--state-scale", o.state_scale,
                 "s of the scaled state [phi, delta, phidot/s, deltadot/s] of the LMIs, 1/s")
      ->capture_default_str();
  app.add_option("--max-refinements", o.max_refinements,
                 "rounds of halving the grid where the fine check fails")
      ->capture_default_str();
  app.add_option("--phi0-deg", o.check.phi0_deg, "initial roll for the torque figures, deg")
      ->capture_default_str();
  app.add_option("--delay-ms", c->delay_ms,
                 "design for a command delay: u = K x + held gains on the commands still in "
                 "flight, stable for every round-trip delay in [0, D] ms (0: the paper's design; "
                 "--zeta, --omega-n, --y-max, --trace-weight and the paper's refinements do not "
                 "apply; --grid defaults to one design speed per 0.25 m/s, --decay-rate to 0)")
      ->check(CLI::Range(0.0, 310.0))
      ->capture_default_str();
  app.add_option("--delay-step-ms", c->delay_step_ms,
                 "with --delay-ms: the delays the design's LMIs are written at, every this many ms "
                 "from 0 to D (the check then looks at every 1 ms)")
      ->check(CLI::Range(1.0, 50.0))
      ->capture_default_str();
  app.add_option("--out", c->out, "where to write the schedule (atomically)")->required();
  app.add_option("--label", o.label, "label, the prefix of the schedule id")->capture_default_str();
  app.add_option("--write-sdpa", c->write_sdpa,
                 "also write the first round's SDP in SDPA sparse format (.dat-s) to this file");
  app.add_flag("--verbose-solver", o.verbose_solver, "show the solver's iteration log on stderr");
  app.add_flag("--quiet", c->quiet, "no progress lines");
  app.add_flag("--json", c->json,
               "print one JSON object on stdout instead of the two result lines: the schedule "
               "written, and the time of each step (ms) per round and in all");
}

// --write-sdpa: the first round's SDP, for running it through another solver by hand.
// Returns 0, or the exit status when the file cannot be written.
int WriteFirstRoundSdpa(const model::LpvModel& bicycle, const gains::SynthesisOptions& o,
                        const std::string& path) {
  std::vector<double> speeds;
  for (int j = 0; j <= o.grid_intervals; ++j) {
    speeds.push_back(o.v_min + (o.v_max - o.v_min) * j / o.grid_intervals);
  }
  const gains::LmiProblem p = gains::BuildLmiProblem(bicycle, speeds, o);
  std::ofstream f(path);
  p.sdp.WriteSdpaSparse(f);
  if (!f) return Usage("--write-sdpa: cannot write " + path);
  return 0;
}

// The two result lines (and the warning) a person reads; returns the exit status, 3 when the
// schedule is certified on part of the range only.
int PrintResult(const gains::SynthesisResult& r, const std::string& out) {
  const auto& last = r.solves.back();
  double total = 0.0;
  for (const auto& s : r.solves) total += s.solution.seconds;
  std::cout << "solver " << last.solver << ": " << gains::ToString(last.solution.status) << " ("
            << last.solution.native_status << "), " << last.solution.iterations
            << " iterations, " << last.solution.seconds << " s on " << last.grid_points
            << " grid speeds (" << r.solves.size() << " solve" << (r.solves.size() > 1 ? "s" : "")
            << ", " << total << " s in all)\n";
  std::cout << "wrote " << out << " (schedule_id " << r.schedule.schedule_id
            << "), certified on " << gains::FormatRanges({r.check.certified}) << "\n";
  if (!r.check.passed) {
    std::cout << "WARNING: the fine check fails at " << gains::FormatRanges(r.check.failing)
              << "; the schedule is certified only on the range above\n";
    return 3;
  }
  return 0;
}

// What a robust design (--speed-error, --model-box) costs: |K(v)| against the nominal design
// of the same options, solved beside it, over the certified range. {} for a nominal design.
nlohmann::ordered_json RobustnessCost(const CommandLine& c, const model::LpvModel& bicycle,
                                      const gains::GainSchedule& robust) {
  if ((c.o.speed_error == 0 && c.o.model_box.empty()) || c.no_cost) return nullptr;
  gains::SynthesisOptions nominal = c.o;
  nominal.speed_error = 0;
  nominal.model_box = {};
  nominal.progress = nullptr;
  gains::SynthesisResult n;
  try {  // the robust file is written: a failing comparison must not fail the design
    n = gains::Synthesize(bicycle, nominal);
  } catch (const std::exception& e) {
    return {{"unknown", std::string("the nominal design failed: ") + e.what()}};
  }
  const gains::GainScheduleEvaluator a(robust), b(n.schedule);
  double lo = INFINITY, hi = 0, v_lo = 0, v_hi = 0;
  const double v0 = robust.certified_range[0], v1 = robust.certified_range[1];
  for (int i = 0; i <= 200; ++i) {
    const double v = v0 + (v1 - v0) * i / 200;
    const double nominal_norm = b.Evaluate(v).K.norm();
    if (!(nominal_norm > 0)) continue;
    const double ratio = a.Evaluate(v).K.norm() / nominal_norm;
    if (ratio < lo) lo = ratio, v_lo = v;
    if (ratio > hi) hi = ratio, v_hi = v;
  }
  if (!(hi > 0)) return {{"unknown", "the nominal design's gains are zero throughout"}};
  return {{"gain_ratio", {{"min", lo}, {"v_at_min", v_lo}, {"max", hi}, {"v_at_max", v_hi}}},
          {"nominal_schedule_id", n.schedule.schedule_id}};
}

void PrintRobustnessCost(const nlohmann::ordered_json& cost) {
  if (cost.is_null()) return;
  if (cost.contains("unknown")) {
    std::printf("cost of robustness unknown: %s\n", cost["unknown"].get<std::string>().c_str());
    return;
  }
  std::printf("cost of robustness: |K(v)| %.2f to %.2f times the nominal design's (least at %.2f m/s, "
              "most at %.2f m/s; the nominal design solved beside it)\n",
              cost["gain_ratio"]["min"].get<double>(), cost["gain_ratio"]["max"].get<double>(),
              cost["gain_ratio"]["v_at_min"].get<double>(), cost["gain_ratio"]["v_at_max"].get<double>());
}

// --delay-ms: the held-input design (held_input_design.h) at the grid speeds, checked at every
// delay in [0, D], written; the margin beside the figures a person compares it with.
int DesignForDelayAndWrite(const CommandLine& c, const model::LpvModel& bicycle) {
  gains::HeldInputDesignOptions o;
  o.delay_s = c.delay_ms / 1e3;
  o.delay_step_s = std::min(c.delay_step_ms, c.delay_ms) / 1e3;
  o.rho = c.o.rho;
  o.decay_rate = c.decay_given ? c.o.decay_rate : 0.0;  // the paper's 0.3 costs ~40 ms of D
  o.actuator_limit = c.o.actuator_limit;
  o.state_scale = c.o.state_scale;
  o.solver = c.o.solver;
  const int intervals =
      c.grid_given ? c.o.grid_intervals
                   : std::max(1, static_cast<int>(std::ceil((c.o.v_max - c.o.v_min) / 0.25 - 1e-9)));
  std::vector<double> speeds;
  for (int j = 0; j <= intervals; ++j) speeds.push_back(c.o.v_min + (c.o.v_max - c.o.v_min) * j / intervals);
  if (c.o.progress) {
    c.o.progress("design for a delay of " + std::to_string(c.delay_ms) + " ms at " +
                 std::to_string(speeds.size()) + " speeds, " +
                 std::to_string(gains::HeldInputCount(o.delay_s, o.period_s)) + " held inputs");
  }
  const gains::HeldInputDesign design = gains::DesignHeldInputFeedback(bicycle, speeds, o);
  gains::CheckReport check;
  const gains::GainSchedule s = gains::HeldInputSchedule(bicycle, design, o, c.o.label, &check);
  gains::WriteGainScheduleFile(s, c.out);
  const gains::DelayMarginOptions margin_options;  // up to 1 s, as riderless-gains check
  const auto margins = gains::ScheduleDelayMargin(s, bicycle, margin_options);
  std::cerr << gains::FormatCheckReport(check);
  if (c.json) {
    nlohmann::ordered_json m = nlohmann::ordered_json::array();
    for (const auto& d : margins) {
      m.push_back({{"v", d.v},
                   {"delay_ms", d.delay_ms ? nlohmann::ordered_json(*d.delay_ms) : nullptr},
                   {"lost_periods", d.lost_periods ? nlohmann::ordered_json(*d.lost_periods) : nullptr}});
    }
    std::cout << nlohmann::ordered_json{{"out", c.out},
                                        {"schedule_id", s.schedule_id},
                                        {"certified_range", s.certified_range},
                                        {"passed", check.passed},
                                        {"solver", o.solver},
                                        {"delay_ms", c.delay_ms},
                                        {"held_inputs", s.held.front().size()},
                                        {"status", s.design.status},
                                        {"solve_time_s", s.design.solve_time_s},
                                        {"delay_margin", m}}
                     .dump()
              << std::endl;
    return check.passed ? 0 : 3;
  }
  std::cout << "solver " << o.solver << ": " << s.design.status << ", "
            << s.design.iterations << " iterations, " << s.design.solve_time_s << " s on "
            << speeds.size() << " speeds, " << s.held.front().size() << " held inputs\n";
  std::cout << "wrote " << c.out << " (schedule_id " << s.schedule_id << "), stable at every delay in [0, "
            << c.delay_ms << "] ms on " << gains::FormatRanges({check.certified}) << "\n";
  std::cout << gains::FormatDelayMargin(margins, margin_options);
  if (!check.passed) {
    std::cout << "WARNING: the check fails at " << gains::FormatRanges(check.failing)
              << "; the schedule is certified only on the range above\n";
    return 3;
  }
  return 0;
}

// Everything after the model is loaded: design, write and report. Throws what Synthesize and
// the writer throw; main turns that into a message and an exit status.
int SynthesizeAndWrite(const CommandLine& c, const model::LpvModel& bicycle,
                       const gains::StepTime& load, const gains::Stopwatch& since_start) {
  if (c.delay_ms > 0) return DesignForDelayAndWrite(c, bicycle);
  if (!c.write_sdpa.empty()) {
    const int status = WriteFirstRoundSdpa(bicycle, c.o, c.write_sdpa);
    if (status != 0) return status;
  }
  const gains::SynthesisResult r = gains::Synthesize(bicycle, c.o);
  const gains::Stopwatch write_time;
  gains::WriteGainScheduleFile(r.schedule, c.out);
  const gains::StepTime write = write_time.Elapsed();
  std::cerr << gains::FormatCheckReport(r.check);
  const nlohmann::ordered_json cost = RobustnessCost(c, bicycle, r.schedule);
  if (c.json) {
    nlohmann::ordered_json report = JsonReport(r, c.out, load, write, since_start.Elapsed());
    if (!cost.is_null()) report["robustness_cost"] = cost;
    std::cout << report.dump() << std::endl;
    return r.check.passed ? 0 : 3;
  }
  const int status = PrintResult(r, c.out);
  PrintRobustnessCost(cost);
  return status;
}

}  // namespace

int main(int argc, char** argv) {
  const gains::Stopwatch since_start;  // the process's own start-up is not in it
  CLI::App app{"riderless-synth: LPV gain-schedule design (Cerone et al. 2010, eqs. 7-10)", "riderless-synth"};
  CommandLine c;
  DeclareOptions(app, &c);
  riderless::process::ParseOrExit(app, argc, argv);
  if (app.count("--disk-radius")) c.o.disk_radius = c.disk_radius;
  c.grid_given = app.count("--grid") > 0;
  if (c.delay_ms > 0) {  // the paper's design's options have no meaning for a design for a delay
    for (const char* name : {"--zeta", "--omega-n", "--disk-radius", "--margin", "--y-max",
                             "--speed-error", "--model-box", "--no-robustness-cost", "--trace-weight",
                             "--one-sided-rate", "--grid-points-only", "--max-refinements",
                             "--phi0-deg", "--write-sdpa"}) {
      if (app.count(name) > 0) {
        return Usage(std::string("--delay-ms does not take ") + name +
                     " (a design for a delay has no pole region, no rate LMIs and no grid "
                     "refinement; see riderless-synth --help)");
      }
    }
  }
  c.decay_given = app.count("--decay-rate") > 0;
  c.o.two_sided_rate = !c.one_sided;
  c.o.segment_conditions = !c.grid_points_only;
  try {
    c.o.model_box = model::ParseModelBox(c.model_box);
  } catch (const std::invalid_argument& e) {
    return Usage(std::string("--model-box: ") + e.what());
  }
  if (!c.quiet) c.o.progress = [](const std::string& line) { std::cerr << line << std::endl; };

  std::optional<model::LpvModel> bicycle;
  const gains::Stopwatch load_time;
  try {
    bicycle = model::LoadModel(c.model_spec);
  } catch (const std::exception& e) {
    return Usage(std::string("--model: ") + e.what());
  }
  const gains::StepTime load = load_time.Elapsed();
  try {
    return SynthesizeAndWrite(c, *bicycle, load, since_start);
  } catch (const gains::InfeasibleDesign& e) {
    std::cerr << "riderless-synth: infeasible: " << e.what() << "\n"
              << "riderless-synth: no file written\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    return Usage(e.what());
  } catch (const std::exception& e) {
    std::cerr << "riderless-synth: " << e.what() << "\nriderless-synth: no file written\n";
    return 1;
  }
}
