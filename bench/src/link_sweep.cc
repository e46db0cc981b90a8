#include "link_sweep.h"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "riderless/gains/delay_margin.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/plant/scenario.h"
#include "riderless/process/child_process.h"
#include "riderless/process/data_dir.h"
#include "riderless/process/gnuplot.h"

namespace riderless::bench {
namespace {

std::string Schedule(const SweepOptions& o) {
  return o.gains.empty() ? process::DataFile("gains/schedules/paper-prototype.json") : o.gains;
}

bool HasDesigned(const SweepOptions& o) {
  return std::find(o.variants.begin(), o.variants.end(), "designed") != o.variants.end();
}

// The schedule a variant's controller runs.
std::string ScheduleOf(const SweepOptions& o, const std::string& variant) {
  return variant == "designed" ? o.delay_design : Schedule(o);
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

SweepPoint RunPoint(const SweepOptions& o, const std::string& pairing, const std::string& variant,
                    double delay, double loss) {
  SweepPoint p{pairing, variant, delay, loss};
  const auto colon = pairing.find(':');
  std::string spec = "delay=" + Num(delay) + ",jitter=" + Num(o.jitter_fraction * delay) +
                     ",loss=" + Num(loss) + ",burst=" + Num(o.burst);
  std::vector<std::string> argv = {
      process::ExecutableDir() + "/riderless", "run", "--scenario", o.scenario, "--mode",
      "lockstep", "--link", spec, "--staleness-budget-ms", Num(o.staleness_budget_ms),
      "--plant-middleware", pairing.substr(0, colon), "--controller-middleware",
      pairing.substr(colon + 1), "--domain", std::to_string(o.domain), "--no-monitor", "--json",
      "--gains", ScheduleOf(o, variant)};
  if (variant == "predict") argv.push_back("--controller-arg=--predict");
  // A bicycle past saying (a steer beyond 90°) gets no answer: in lockstep each such period
  // would wait the plant's whole timeout (1 s) before counting its command missing.
  argv.push_back("--plant-arg=--lockstep-timeout-ms=20");
  process::ChildProcess run(argv);
  p.exit_code = run.Wait(std::chrono::seconds(120));
  if (p.exit_code == -1) p.exit_code = run.Stop(SIGKILL, std::chrono::seconds(1));
  const auto lines = run.StdoutLines();
  if (lines.empty()) return p;
  const auto s = nlohmann::json::parse(lines.back(), nullptr, false);
  if (!s.is_object() || !s["plant"].is_object()) return p;
  const auto& plant = s["plant"];
  p.up = !plant.value("fallen", true);
  p.phi_max_deg = plant.value("phi_max_abs_rad", 0.0) * 180 / 3.14159265358979323846;
  if (plant.contains("latency_us")) p.latency_p99_ms = plant["latency_us"].value("p99", 0.0) / 1e3;
  return p;
}

}  // namespace

std::vector<SweepPoint> RunSweep(const SweepOptions& o, void (*progress)(const SweepPoint&)) {
  if (HasDesigned(o) && o.delay_design.empty()) {
    throw std::invalid_argument("--variants designed: needs --delay-design FILE (riderless-synth --delay-ms)");
  }
  std::vector<SweepPoint> out;
  for (const auto& pairing : o.pairings) {
    if (pairing.find(':') == std::string::npos) {
      throw std::invalid_argument("--pairings: '" + pairing + "'; expected PLANT:CONTROLLER");
    }
    for (const auto& variant : o.variants) {
      for (double loss : o.losses) {
        for (double delay : o.delays_ms) {
          out.push_back(RunPoint(o, pairing, variant, delay, loss));
          if (progress) progress(out.back());
        }
      }
    }
  }
  return out;
}

double SweepMarginMs(const SweepOptions& o, bool designed) {
  const std::string file = designed ? o.delay_design : Schedule(o);
  const gains::GainSchedule s = gains::ParseGainScheduleFile(file);
  const auto margins = gains::ScheduleDelayMargin(s, s.model);
  const plant::Scenario scenario = plant::LoadScenario(o.scenario);
  std::vector<double> speeds;
  for (double t = 0; t <= scenario.duration; t += 0.05) speeds.push_back(scenario.speed.At(t));
  const auto least = gains::LeastDelayMargin(margins, speeds);
  if (!least) throw std::invalid_argument(file + ": no delay margin at the run's speeds");
  return least->delay_ms;
}

nlohmann::json SweepJson(const SweepOptions& o, const std::vector<SweepPoint>& points, double margin_ms,
                         double designed_margin_ms) {
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& p : points) {
    runs.push_back({{"pairing", p.pairing}, {"variant", p.variant}, {"delay_ms", p.delay_ms},
                    {"jitter_ms", o.jitter_fraction * p.delay_ms}, {"loss", p.loss},
                    {"up", p.up}, {"phi_max_deg", p.phi_max_deg},
                    {"latency_p99_ms", p.latency_p99_ms}, {"exit_code", p.exit_code}});
  }
  // Per pairing and variant: the largest one-way delay up at every delay up to it, per loss.
  nlohmann::json region = nlohmann::json::object();
  for (const auto& pairing : o.pairings) {
    for (const auto& variant : o.variants) {
      nlohmann::json per_loss = nlohmann::json::object();
      for (double loss : o.losses) {
        double up_to = -1;
        for (double delay : o.delays_ms) {
          const auto it = std::find_if(points.begin(), points.end(), [&](const SweepPoint& p) {
            return p.pairing == pairing && p.variant == variant && p.delay_ms == delay && p.loss == loss;
          });
          if (it == points.end() || !it->up) break;
          up_to = delay;
        }
        per_loss[Num(loss)] = up_to;
      }
      region[pairing][variant] = per_loss;
    }
  }
  nlohmann::json j = {{"tool", "riderless-bench-link"},
                      {"scenario", o.scenario},
                      {"schedule", Schedule(o)},
                      {"jitter_fraction", o.jitter_fraction},
                      {"burst", o.burst},
                      {"staleness_budget_ms", o.staleness_budget_ms},
                      {"delay_margin_ms", margin_ms},
                      {"up_to_one_way_ms", region},
                      {"runs", runs}};
  if (designed_margin_ms >= 0) {
    j["delay_design"] = o.delay_design;
    j["designed_delay_margin_ms"] = designed_margin_ms;
  }
  return j;
}

void DrawSweep(const std::vector<SweepPoint>& points, const SweepOptions& o, double margin_ms,
               double designed_margin_ms, const std::string& path) {
  std::ostringstream g;
  g << process::GnuplotTerminal(path, 1400, 900, "--plot " + path);
  g << "set multiplot layout 2,2 title " << process::GnuplotQuote(
           o.scenario + " in lockstep through the link model: up (filled) or fallen (open); jitter " +
           Num(o.jitter_fraction) + " x delay, bursts of " + Num(o.burst)) << "\n";
  g << "set xlabel 'one-way delay (ms)'\nset ylabel 'loss'\nset yrange [-0.02:*]\nset key outside right\n";
  for (const auto& pairing : o.pairings) {
    g << "set title " << process::GnuplotQuote("plant:controller " + pairing) << "\n";
    g << "set arrow 1 from " << margin_ms / 2 << ", graph 0 to " << margin_ms / 2
      << ", graph 1 nohead dt 2 lc rgb 'black'\n";
    g << "set label 1 'margin/2' at " << margin_ms / 2 << ", graph 1.03 center\n";
    if (designed_margin_ms >= 0) {
      g << "set arrow 2 from " << designed_margin_ms / 2 << ", graph 0 to " << designed_margin_ms / 2
        << ", graph 1 nohead dt 2 lc rgb '#2ca02c'\n";
      g << "set label 2 'designed margin/2' at " << designed_margin_ms / 2
        << ", graph 1.09 center tc rgb '#2ca02c'\n";
    }
    g << "plot ";
    bool first = true;
    for (const auto& variant : o.variants) {
      for (const bool up : {true, false}) {
        g << (first ? "" : ", ") << "'-' using 1:2 with points pt " << (up ? 7 : 6) << " ps 1.4 lc "
          << (variant == "plain" ? "rgb '#1f77b4'" : variant == "predict" ? "rgb '#d62728'" : "rgb '#2ca02c'")
          << " title "
          << process::GnuplotQuote(variant + (up ? " up" : " fell"));
        first = false;
      }
    }
    g << "\n";
    int k = 0;
    for (const auto& variant : o.variants) {
      // The variants a little apart, so that all show at one point.
      const double dy = 0.006 * (k++ - 0.5 * (static_cast<double>(o.variants.size()) - 1));
      for (const bool up : {true, false}) {
        bool any = false;
        for (const auto& p : points) {
          if (p.pairing == pairing && p.variant == variant && p.up == up) {
            g << p.delay_ms << " " << p.loss + dy << "\n";
            any = true;
          }
        }
        if (!any) g << "NaN NaN\n";
        g << "e\n";
      }
    }
  }
  g << "unset multiplot\n";
  process::RunGnuplot(g.str(), "--plot " + path);
}

}  // namespace riderless::bench
