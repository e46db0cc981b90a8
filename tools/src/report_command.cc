// riderless report --out DIR: the paper's three experiments (lockstep, through the real
// services and middleware) — the controlled and slapped ones under both shipped schedules,
// the least-gain one and the paper-sized one, drawn together; the controlled one again on
// the sensor chain, its estimated roll against the true —, the open-loop
// eigen-analysis, the check and proof of both schedules and the slap accounted for with its
// one unknown (slap_account.h), written as DIR/index.html: each of the paper's figures beside
// ours, and every number the paper prints beside ours with the difference explained
// (paper_claims.h).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "paper_claims.h"
#include "report_html.h"
#include "riderless/bus/options.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"
#include "riderless/gains/robustness_plot.h"
#include "riderless/gains/schedule_plot.h"
#include "riderless/model/model_box.h"
#include "riderless/model/model_loader.h"
#include "riderless/plant/model_inspection.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/scenario.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"
#include "riderless/process/data_dir.h"
#include "run_plot.h"
#include "sensor_account.h"
#include "slap_account.h"
#include "subcommand.h"
#include "verdict.h"

namespace riderless::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct ReportOptions {
  std::string out;
  std::string gains, paper_gains;
  std::string plant_mw, controller_mw;
  int domain = 0;
  bool json = false;
};

// One of the paper's experiments: the scenario, the figures it stands for, and the points
// the paper states on them (drawn on our picture as rings).
struct Experiment {
  std::string scenario, id, title, caption, ours;
  std::vector<PaperPoint> points;
};

std::vector<Experiment> Experiments() {
  constexpr double kDeg = 1.0;  // the plot's φ panel is in degrees already
  return {
      {"paper-uncontrolled", "fig8", "Fig. 8: the uncontrolled bicycle",
       "“Uncontrolled bicycle. Evolution of the roll angle φ(t). The riderless prototype is pushed to a "
       "speed v(t) = 3 m/s and then released. For this speed the open-loop system is unstable. The roll "
       "angle reaches about 20° after 3.5 s before falling down.”",
       "",
       {{PaperPoint::kRoll, 3.5, 20 * kDeg, "paper: about 20° after 3.5 s"}}},
      {"paper-controlled", "fig9", "Figs. 9–11: the controlled bicycle",
       "“After about 10 s, the amplitude of the bicycle roll angle is driven to 0.1° starting from the "
       "initial condition −2.25°.” (Fig. 9) “The absolute value of the amplitude of the steering torque "
       "remains less than 1.5 N·m.” (Fig. 10) “The bicycle speed thus decreases after the operator "
       "releases it, starting from 1.7 m/s. After 10.5 s the vehicle reaches the end of the room.” (Fig. 11)",
       "",
       {{PaperPoint::kRoll, 0.0, -2.25, "paper: φ(0) = −2.25°"},
        {PaperPoint::kRoll, 10.0, 0.1, "paper: about 0.1° after 10 s"},
        {PaperPoint::kSpeed, 0.0, 1.7, "paper: 1.7 m/s"},
        {PaperPoint::kSpeed, 10.5, 1.0, "paper: 1 m/s at 10.5 s"}}},
      {"paper-slap", "fig13", "Figs. 13–15: the slapped bicycle",
       "“As a consequence of the disturbance, the roll angle reaches about −2.75° at t ≈ 0.6 s, after "
       "which it is attenuated by the linear parameter-varying control system, decreasing to less than "
       "0.75° around t ≈ 5.6 s.” (Fig. 13, a slap of about 26 N·m) “The absolute value of T_δ(t) remains "
       "less than 1.5 N·m.” (Fig. 14) Speed from 2.1 m/s to about 1.6 m/s (Fig. 15).",
       "",
       {{PaperPoint::kRoll, 0.6, -2.75, "paper: −2.75° at 0.6 s"},
        {PaperPoint::kRoll, 5.6, 0.75, "paper: below 0.75° at 5.6 s"},
        {PaperPoint::kSpeed, 0.0, 2.1, "paper: 2.1 m/s"}}},
  };
}

json LastJson(const process::ChildProcess& p) {
  const auto lines = p.StdoutLines();
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    auto j = json::parse(*it, nullptr, false);
    if (j.is_object()) return j;
  }
  return nullptr;
}

// One experiment through `riderless run` (the real services, lockstep so the physics is the
// same on any machine) with the schedule file `gains` ("": the controller's default): its
// summary, and its record read back.
json RunExperiment(const ReportOptions& o, const std::string& scenario, const std::string& record,
                   const std::string& gains, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> argv = {process::ExecutableDir() + "/riderless", "run", "--scenario", scenario,
                                   "--mode", "lockstep", "--record", record, "--json",
                                   "--domain", std::to_string(o.domain)};
  if (!gains.empty()) argv.insert(argv.end(), {"--gains", gains});
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (!o.plant_mw.empty()) argv.insert(argv.end(), {"--plant-middleware", o.plant_mw});
  if (!o.controller_mw.empty()) argv.insert(argv.end(), {"--controller-middleware", o.controller_mw});
  std::cerr << "riderless report: running " << scenario << (gains.empty() ? "" : " with " + gains)
            << (extra.empty() ? "" : " (" + std::to_string(extra.size()) + " more arguments)") << " (lockstep)\n";
  process::ChildProcess run(argv);
  const int rc = run.Wait(std::chrono::minutes(3));
  if (rc == -1) run.Kill();
  json summary = LastJson(run);
  if (!summary.is_object()) {
    throw std::runtime_error("riderless run --scenario " + scenario + " left no summary (exit " +
                             std::to_string(rc) + "):\n" + run.Describe());
  }
  return summary;
}

std::string Headline(const json& summary) {
  const std::string text = FormatVerdict(summary, JudgeRun(summary));
  return text.substr(0, text.find('\n'));
}

// A run of one experiment under one schedule.
struct ExperimentRun {
  json summary;
  plant::Record record;
  std::string headline;
  bool as_expected = false;
};

ExperimentRun RunOne(const ReportOptions& o, const Experiment& x, const fs::path& dir,
                     const std::string& gains, const std::string& suffix) {
  ExperimentRun r;
  const std::string record = (dir / (x.scenario + suffix + ".csv")).string();
  r.summary = RunExperiment(o, x.scenario, record, gains);
  r.as_expected = JudgeRun(r.summary).exit_code == kRunAsExpected;
  r.headline = Headline(r.summary);
  r.record = plant::ReadRecordFile(record);
  return r;
}

// The two schedules the experiments run under: the shipped least-gain one (or --gains) and
// the paper-sized one (or --paper-gains).
struct Schedules {
  std::string least_path, paper_path;
  gains::GainSchedule least, paper;
};

Schedules LoadSchedules(const ReportOptions& o) {
  Schedules s;
  s.least_path = o.gains.empty() ? process::DataFile("gains/schedules/paper-prototype.json") : o.gains;
  s.paper_path = o.paper_gains.empty() ? process::DataFile("gains/schedules/paper-gain-size.json") : o.paper_gains;
  s.least = gains::ParseGainScheduleFile(s.least_path);
  s.paper = gains::ParseGainScheduleFile(s.paper_path);
  return s;
}

// The experiments, each drawn once with the paper's stated values; those with a controller
// are run under both schedules and drawn together. Fills the evidence and the page.
bool RunExperiments(const ReportOptions& o, const fs::path& dir, const Schedules& sch, PaperEvidence& e,
                    ReportPage& page) {
  bool all = true;
  for (const auto& x : Experiments()) {
    ExperimentRun a = RunOne(o, x, dir, o.gains, "");
    std::optional<ExperimentRun> b;
    if (x.scenario != "paper-uncontrolled") b = RunOne(o, x, dir, sch.paper_path, "-paper-gain-size");
    all = all && a.as_expected && (!b || b->as_expected);
    page.verdicts.push_back(a.headline + (b ? " [" + sch.least.label + "]" : ""));
    if (b) page.verdicts.push_back(b->headline + " [" + sch.paper.label + "]");
    RunPlotOptions plot;
    plot.title = x.title + " — this build (" + x.scenario + ", plant " + a.summary["middleware"]["plant"].get<std::string>() +
                 (a.summary["middleware"]["controller"].is_string()
                      ? ", controller " + a.summary["middleware"]["controller"].get<std::string>() : std::string()) + ")";
    plot.paper = x.points;
    if (b) {
      plot.second = &b->record;
      plot.first_label = sch.least.label + " (least gain)";
      plot.second_label = sch.paper.label + " (the paper's gain size)";
    }
    const std::string png = (dir / (x.id + ".png")).string();
    PlotRun(a.record, png, plot);
    std::string ours = a.headline.substr(a.headline.find(':') + 2);
    if (b) ours = sch.least.label + ": " + ours + "; " + sch.paper.label + ": " + b->headline.substr(b->headline.find(':') + 2);
    page.figures.push_back(FigurePair{x.id, x.title, x.caption, png, ours});
    if (x.scenario == "paper-uncontrolled") {
      e.uncontrolled = std::move(a.record);
      e.uncontrolled_summary = a.summary;
    } else if (x.scenario == "paper-controlled") {
      e.controlled = std::move(a.record);
      e.controlled_summary = a.summary;
      e.controlled_paper_gain = std::move(b->record);
      e.controlled_paper_gain_summary = b->summary;
    } else {
      e.slap = std::move(a.record);
      e.slap_summary = a.summary;
      e.slap_paper_gain = std::move(b->record);
      e.slap_paper_gain_summary = b->summary;
    }
  }
  return all;
}

// The controlled run on a real bicycle's sensor chain (issue 29): through the services like
// the others, extended so that the gyro's drift would matter (the prototype's chain fell at
// about 30 s), recorded with the estimate beside the truth; and the prototype's chain on the
// same sensors in-process for contrast. Drawn after Fig. 9. True if it did what the scenario
// expects.
constexpr double kSensorRunS = 120.0;

bool SensorExperiment(const ReportOptions& o, const fs::path& dir, const Schedules& sch, PaperEvidence& e,
                      ReportPage& page) {
  const std::string record = (dir / "paper-controlled-sensors.csv").string();
  char duration[32];
  std::snprintf(duration, sizeof duration, "%g", kSensorRunS);
  e.controlled_sensors_summary = RunExperiment(
      o, "paper-controlled", record, o.gains, {"--duration", duration, "--record-estimate", "--plant-arg=--sensors"});
  e.controlled_sensors = plant::ReadRecordFile(record);
  e.sensors = MeasureSensorRun(e.controlled_sensors);
  e.prototype_chain = SimulatePrototypeChain("paper-controlled", sch.least, kSensorRunS);
  const json& summary = e.controlled_sensors_summary;
  page.verdicts.push_back(Headline(summary) + " [" + sch.least.label + ", on the sensor chain]");
  const SensorRunStats& s = e.sensors;
  const PrototypeChainRun& p = e.prototype_chain;
  char proto[96];
  if (p.fallen) {
    std::snprintf(proto, sizeof proto, "the prototype chain, fell at %.1f s", p.t_end);
  } else {
    std::snprintf(proto, sizeof proto, "the prototype chain, upright for %.0f s", p.t_end);
  }
  SensorPlotOptions plot;
  plot.title = "Fig. 9 on a real bicycle's sensors — this build (paper-controlled for " + std::string(duration) +
               " s, riderless-plant --sensors, plant " + summary["middleware"]["plant"].get<std::string>() + ")";
  plot.prototype = &p.record;
  plot.prototype_label = proto;
  const std::string png = (dir / "fig9-sensors.png").string();
  PlotSensorRun(e.controlled_sensors, png, plot);
  char ours[600];
  std::snprintf(ours, sizeof ours,
                "true |φ| ≤ %.2f° after %.0f s, ≤ %.2f° after %.0f s; φ̂ − φ %.3f° rms, %.3f° at most; "
                "%s",
                s.max_phi_after_settle_deg, s.settle_s, s.max_phi_after_late_deg, s.late_s, s.error_rms_deg,
                s.error_max_deg, proto);
  auto at = std::find_if(page.figures.begin(), page.figures.end(), [](const FigurePair& f) { return f.id == "fig9"; });
  page.figures.insert(at == page.figures.end() ? at : at + 1,
                      FigurePair{"fig9-sensors", "Fig. 9 on a real bicycle's sensors: estimated against true roll",
                                 "“A rate gyro is used to measure the roll velocity φ̇(t), while numerical "
                                 "integration of its output provides an estimate of the roll angle φ(t).” "
                                 "(Sensors) The paper can only draw that estimate; here the truth is beside it.",
                                 png, ours});
  return JudgeRun(summary).exit_code == kRunAsExpected;
}

json SensorRunJson(const PaperEvidence& e) {
  return {{"summary", e.controlled_sensors_summary},
          {"measured", SensorRunStatsJson(e.sensors)},
          {"prototype_chain", {{"fallen", e.prototype_chain.fallen}, {"t_end_s", e.prototype_chain.t_end}}}};
}

// A run's command latency (p99, round trip) over the speeds it went through, for the delay
// margin's panel (issue 26: the margin and what a run used of it, on the same axes); a run
// without the figure is drawn at 0 over no speeds.
gains::MeasuredLatency RunLatency(const std::string& name, const json& summary, const plant::Record& record) {
  gains::MeasuredLatency m;
  const json plant = summary.is_object() ? summary.value("plant", json()) : json();
  if (!plant.is_object() || !plant.contains("latency_us") || record.rows.empty()) return m;
  m.v_min = m.v_max = record.rows.front().v;
  for (const auto& row : record.rows) m.v_min = std::min(m.v_min, row.v), m.v_max = std::max(m.v_max, row.v);
  m.latency_ms = plant["latency_us"].value("p99", 0.0) / 1e3;
  char label[96];
  std::snprintf(label, sizeof label, "%s: command latency p99 %.2f ms", name.c_str(), m.latency_ms);
  m.label = label;
  return m;
}

// The design figures (Figs. 5, 12, 16), one per schedule, after the open loop's.
void DesignFigures(const fs::path& dir, PaperEvidence& e, ReportPage& page) {
  const char* caption =
      "“The root locus for the closed-loop system lies in the region defined by the damping ratio "
      "constraints corresponding to ζ ≥ 0.6.” (Fig. 5, v from 0 to 5 m/s) “The controller gain "
      "k_φ takes values between −25 [N·m/rad] and −35 [N·m/rad] when the bicycle speed ranges "
      "between 2.1 m/s and 1.6 m/s.” (Fig. 16)";
  auto figure = [&](const gains::GainSchedule& s, const gains::CheckReport& c, const std::string& id,
                    const std::string& what, const std::vector<gains::MeasuredLatency>& latency) {
    const std::string png = (dir / (id + ".png")).string();
    gains::PlotSchedule(s, c, png, latency);
    return FigurePair{id, "Figs. 5, 12, 16: the gain-scheduled design, " + what, caption, png,
                      "schedule " + s.schedule_id + ", on the check's fine grid; proved on " +
                          std::to_string(c.proof.segments.size() - c.proof.unproved_segments) + " of " +
                          std::to_string(c.proof.segments.size()) + " segments"};
  };
  page.figures.insert(page.figures.begin() + 1,
                      figure(e.schedule, e.check, "fig5-12", "least gain",
                             {RunLatency("controlled run", e.controlled_summary, e.controlled),
                              RunLatency("slap", e.slap_summary, e.slap)}));
  page.figures.insert(page.figures.begin() + 2,
                      figure(e.paper_gain_schedule, e.paper_gain_check, "fig5-12-paper-gain-size",
                             "the paper's gain size",
                             {RunLatency("controlled run", e.controlled_paper_gain_summary, e.controlled_paper_gain),
                              RunLatency("slap", e.slap_paper_gain_summary, e.slap_paper_gain)}));
}

// What the closed loop tolerates over speed (issue 29), both schedules in one figure, after
// the design figures.
void RobustnessFigure(const fs::path& dir, const PaperEvidence& e, ReportPage& page) {
  const gains::RobustnessReport least = gains::ComputeRobustness(e.schedule, e.schedule.model);
  const gains::RobustnessReport paper =
      gains::ComputeRobustness(e.paper_gain_schedule, e.paper_gain_schedule.model);
  // Beside them the two shipped robust designs (issue 29): what designing for the errors buys.
  const gains::GainSchedule speed = gains::ParseGainScheduleFile(process::DataFile("gains/schedules/paper-prototype-robust.json"));
  const gains::GainSchedule box = gains::ParseGainScheduleFile(process::DataFile("gains/schedules/paper-prototype-box.json"));
  const gains::RobustnessReport speed_r = gains::ComputeRobustness(speed, speed.model);
  const gains::RobustnessReport box_r = gains::ComputeRobustness(box, box.model);
  const std::string png = (dir / "robustness.png").string();
  gains::PlotRobustness({{"least gain", least}, {"paper-sized", paper}, {"speed error 10 %", speed_r},
                         {"model box", box_r}}, png);
  auto at = [](const gains::RobustnessReport& r, double v) {
    for (const auto& s : r.speeds) {
      if (std::abs(s.v - v) < 1e-9) return s;
    }
    // The sentence quotes these speeds: a schedule not certified there has no figure to quote.
    throw std::runtime_error("riderless report: no robustness figures at " + std::to_string(v) +
                             " m/s (outside a schedule's certified range)");
  };
  const auto gravity = [&](const gains::RobustnessReport& r) {
    return at(r, 2.1).model_terms[static_cast<int>(model::ModelTerm::kGravity)].hi;
  };
  char ours[600];
  std::snprintf(ours, sizeof ours,
                "r_max at 1.6 m/s is %.3f (least gain) and %.3f (paper-sized), where a speed "
                "read 10 %% high needs 1.1; at 0.5 m/s the loop recovers from %.2f° and %.2f° of "
                "roll (simulated), less than the paper's −2.25° start; at 2.1 m/s a gravity term "
                "%.2f× (least gain) or %.2f× (model box) is tolerated; at 0.2 m/s a roll offset "
                "of %.2f° takes the whole actuator",
                at(least, 1.6).speed_scale.hi, at(paper, 1.6).speed_scale.hi,
                at(least, 0.5).roll_simulated_deg, at(paper, 0.5).roll_simulated_deg, gravity(least),
                gravity(box_r), at(least, 0.2).offset_held_deg);
  const std::string sentence = ours;
  page.figures.insert(page.figures.begin() + 3,
                      FigurePair{"robustness", "What the loop tolerates over speed (not in the paper)",
                                 "The paper certifies the region for the speed it is given; it "
                                 "does not say how wrong a speed reading may be, nor how large a "
                                 "start the 1.5 N·m actuator recovers from.",
                                 png, sentence});
}

// index.html, report.json and the lines on stdout (or the JSON). Returns the exit status.
int WritePage(const ReportOptions& o, const fs::path& dir, const ReportPage& page, const PaperEvidence& e,
              bool all_as_expected) {
  {
    std::ofstream html(dir / "index.html");
    html << ReportHtml(page);
    if (!html) throw std::runtime_error("cannot write " + (dir / "index.html").string());
  }
  json claims = json::array();
  int agree = 0;
  for (const auto& c : page.claims) {
    claims.push_back(c.ToJson());
    agree += c.agrees ? 1 : 0;
  }
  json out = {{"index", (dir / "index.html").string()},
              {"as_expected", all_as_expected},
              {"verdicts", page.verdicts},
              {"claims", claims},
              {"runs", {{"paper-uncontrolled", e.uncontrolled_summary}, {"paper-controlled", e.controlled_summary},
                        {"paper-slap", e.slap_summary}}},
              {"paper_gain_runs", {{"schedule_id", e.paper_gain_schedule.schedule_id},
                                   {"paper-controlled", e.controlled_paper_gain_summary},
                                   {"paper-slap", e.slap_paper_gain_summary}}},
              {"slap_account", SlapAccountJson(e)},
              {"sensor_run", SensorRunJson(e)}};
  {
    std::ofstream j(dir / "report.json");
    j << out.dump(2) << "\n";
  }
  if (o.json) {
    std::cout << out.dump() << std::endl;
  } else {
    std::cout << "wrote " << (dir / "index.html").string() << "\n";
    for (const auto& v : page.verdicts) std::cout << "  " << v << "\n";
    std::cout << "  the paper's numbers: " << agree << " of " << page.claims.size()
              << " agree; the others differ for the reasons the table gives\n";
  }
  return all_as_expected ? 0 : 1;
}

// The slap with the pulse fitted to the paper's peak for each schedule (in-process, the
// lockstep simulator), drawn together after the slap's own figure.
void FittedSlapFigure(const fs::path& dir, const PaperEvidence& e, ReportPage& page) {
  auto run = [](const gains::GainSchedule& s, double pulse) {
    plant::Scenario sc = plant::NamedScenario("paper-slap");
    sc.disturbances.at(0).duration = pulse;
    return SimulateScenario(sc, s);
  };
  const plant::Record a = run(e.schedule, e.slap_fit.pulse_s);
  const plant::Record b = run(e.paper_gain_schedule, e.slap_fit_paper_gain.pulse_s);
  RunPlotOptions plot;
  plot.title = "Figs. 13–15 with the slap's one unknown fitted: the pulse that gives the paper's −2.75° (in-process)";
  for (const auto& x : Experiments()) {
    if (x.scenario == "paper-slap") plot.paper = x.points;
  }
  plot.second = &b;
  char la[96], lb[96];
  std::snprintf(la, sizeof la, "%s, %.0f ms", e.schedule.label.c_str(), e.slap_fit.pulse_s * 1e3);
  std::snprintf(lb, sizeof lb, "%s, %.0f ms", e.paper_gain_schedule.label.c_str(), e.slap_fit_paper_gain.pulse_s * 1e3);
  plot.first_label = la;
  plot.second_label = lb;
  const std::string png = (dir / "fig13-fitted.png").string();
  PlotRun(a, png, plot);
  auto at = std::find_if(page.figures.begin(), page.figures.end(), [](const FigurePair& f) { return f.id == "fig13"; });
  page.figures.insert(at == page.figures.end() ? at : at + 1,
                      FigurePair{"fig13-fitted", "Fig. 13, the slap fitted to its peak",
                                 "The paper states the slap's torque (“about 26 N·m”, “impulsive”), not its "
                                 "duration: the one unknown. Fitted here to the peak (−2.75°), the rest is a "
                                 "prediction: “the roll angle reaches about −2.75° at t ≈ 0.6 s … decreasing to "
                                 "less than 0.75° around t ≈ 5.6 s.”",
                                 png, "the pulse fitted per schedule; the table below compares what the fit did not use"});
}

// The slap's account as its own table, after the figures.
ReportTable SlapTable(const PaperEvidence& e) {
  return {"slap", "The slap, accounted for with its one unknown",
          SlapAccountText(e.slap_fit, e.slap_fit_paper_gain, e.slowest_pole, e.slowest_pole_paper_gain),
          SlapHeader(e), SlapRows(e)};
}

int Report(const ReportOptions& o) {
  fs::create_directories(o.out);
  const fs::path dir = o.out;
  const Schedules sch = LoadSchedules(o);
  PaperEvidence e;
  ReportPage page;
  page.heading = "riderless " + std::string(process::Version()) + ": Cerone et al. (2010), redrawn and checked";
  const auto when = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char stamp[64];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M UTC", std::gmtime(&when));
  page.facts.push_back(std::string("Made ") + stamp + " by riderless report: the paper's three experiments "
                       "through the real plant, controller and monitor processes on DDS (lockstep: time "
                       "advances with each command, so the physics does not depend on the machine's load).");
  page.facts.push_back("Gain schedules: " + sch.least.schedule_id + " (least gain" +
                       (o.gains.empty() ? ", shipped" : ", " + o.gains) + ") and " + sch.paper.schedule_id +
                       " (the paper's gain size" + (o.paper_gains.empty() ? ", shipped" : ", " + o.paper_gains) +
                       "): the controlled and slapped runs are made with each and drawn together.");
  page.facts.push_back("The controlled run is made once more on the simulated sensor chain (riderless-plant "
                       "--sensors: a drifting gyro, an accelerometer, the pot and the wheel encoder, the host's "
                       "estimator), extended, and drawn against the truth.");
  bool all_as_expected = RunExperiments(o, dir, sch, e, page);
  all_as_expected = SensorExperiment(o, dir, sch, e, page) && all_as_expected;
  // The open loop (Figs. 3–4) and the design (Figs. 5, 12, 16).
  const auto bicycle = model::LoadModel("paper");
  e.eigenvalues = plant::EigenvalueReport(bicycle, plant::ParseSpeedRange("0:10:0.05"));
  const std::string eig_png = (dir / "fig3-4.png").string();
  plant::PlotEigenvalues(e.eigenvalues, eig_png);
  page.figures.insert(page.figures.begin(),
                      FigurePair{"fig3", "Figs. 3–4: the open-loop eigenvalues",
                       "“When the speed v(t) is zero, the system has four real eigenvalues, λ1 = 3.23, λ2 = −3.23, "
                       "λ3 = 3.74, and λ4 = −3.74 … the eigenvalues λ1 and λ3 meet and become complex conjugate "
                       "at v(t) ≈ 0.5 m/s … this mode is called the weave mode, which becomes stable at the speed "
                       "v_w ≈ 3.4 m/s. The eigenvalue λ2 … becomes unstable at the critical speed v_c ≈ 4.1 m/s.”",
                       eig_png, "the paper's printed A(v), v from 0 to 10 m/s"});
  e.schedule = sch.least;
  gains::CheckOptions with_margin;  // the margin panel, with the runs' latency (issue 26)
  with_margin.delay_margin = true;
  e.check = gains::CheckSchedule(e.schedule, e.schedule.model, with_margin);
  e.paper_gain_schedule = sch.paper;
  e.paper_gain_check = gains::CheckSchedule(e.paper_gain_schedule, e.paper_gain_schedule.model, with_margin);
  DesignFigures(dir, e, page);
  RobustnessFigure(dir, e, page);
  AccountForTheSlap(e);
  FittedSlapFigure(dir, e, page);
  page.claims = PaperClaims(e);
  page.tables.push_back(SlapTable(e));
  return WritePage(o, dir, page, e, all_as_expected);
}

}  // namespace

Subcommand AddReport(CLI::App& riderless) {
  auto o = std::make_shared<ReportOptions>();
  CLI::App* cmd = riderless.add_subcommand(
      "report", "run the paper's three experiments (the controlled one again on the sensor chain), its "
                "eigen-analysis and the schedule check, and write DIR/index.html: each paper figure "
                "beside ours, every number it prints beside ours");
  cmd->add_option("--out", o->out, "the folder to write index.html (and the records, pictures, report.json) to")
      ->required();
  cmd->add_option("--gains", o->gains, "gain schedule file (default: the shipped least-gain schedule)");
  cmd->add_option("--paper-gains", o->paper_gains,
                  "the second schedule the controlled and slapped runs are made with (default: the "
                  "shipped paper-sized schedule, gains/schedules/paper-gain-size.json)");
  const auto mw = CLI::IsMember({"fastdds", "cyclonedds"});
  cmd->add_option("--plant-middleware", o->plant_mw, "fastdds | cyclonedds")->check(mw);
  cmd->add_option("--controller-middleware", o->controller_mw, "fastdds | cyclonedds")->check(mw);
  cmd->add_option("--domain", o->domain, "DDS domain id (default: $RIDERLESS_DOMAIN, else 0)")
      ->envname("RIDERLESS_DOMAIN")
      ->check(CLI::Range(0, bus::kMaxDomainId));
  cmd->add_flag("--json", o->json, "print {\"index\", \"as_expected\", \"verdicts\", \"claims\", \"runs\", \"paper_gain_runs\", \"slap_account\", \"sensor_run\"} as one JSON object");
  cmd->footer("Exit status: 0 written, and each experiment did what its scenario expects; 1 an "
              "experiment did not, or a step failed (said on stderr); 2 usage.");
  return {cmd, [o] { return Report(*o); }};
}

}  // namespace riderless::tools
