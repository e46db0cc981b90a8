#include "riderless/gains/robustness_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "riderless/process/gnuplot.h"

namespace riderless::gains {
namespace {

std::string Num(double x) {
  if (!std::isfinite(x)) return "NaN";  // beyond the scan: not drawn
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};

// One panel: column `col` of every schedule's block against v, solid; with `dashed_col` the
// same schedules' second figure, dashed (the bound beside the simulation).
std::string Panel(std::size_t n, int col, const std::string& what, int dashed_col = 0,
                  const std::string& dashed_what = "") {
  std::ostringstream g;
  g << "plot ";
  for (std::size_t i = 0; i < n; ++i) {
    const char* c = kColours[i % 4];
    if (i > 0) g << ", ";
    g << "$s" << i << " using 1:" << col << " with linespoints lw 2 pt 7 ps 0.6 lc rgb '" << c
      << "' title sprintf('%s, " << what << "', name" << i << ")";
    if (dashed_col > 0) {
      g << ", $s" << i << " using 1:" << dashed_col << " with linespoints dt 2 lw 2 pt 6 ps 0.6 lc rgb '"
        << c << "' title sprintf('%s, " << dashed_what << "', name" << i << ")";
    }
  }
  return g.str();
}

}  // namespace

std::string RobustnessPlotScript(const std::vector<NamedRobustness>& schedules,
                                 const std::string& path) {
  std::ostringstream g;
  g << process::GnuplotTerminal(path, 1500, 980, "--plot " + path);
  // Per schedule: v, r_max of the sampled loop, the disk margin α, the roll bound and the
  // simulated recoverable roll (degrees), the gravity term's largest and the stiffness term's
  // smallest factor, the roll offset the actuator holds (degrees).
  for (std::size_t i = 0; i < schedules.size(); ++i) {
    g << "name" << i << " = " << process::GnuplotQuote(schedules[i].first) << "\n$s" << i << " << EOD\n";
    for (const SpeedRobustness& s : schedules[i].second.speeds) {
      g << Num(s.v) << ' ' << Num(s.speed_scale.hi) << ' ' << Num(s.disk_alpha) << ' '
        << Num(s.roll_bound_deg) << ' ' << Num(s.roll_simulated_deg) << ' '
        << Num(s.model_terms[static_cast<int>(model::ModelTerm::kGravity)].hi) << ' '
        << Num(s.model_terms[static_cast<int>(model::ModelTerm::kStiffness)].lo) << ' '
        << Num(std::min(s.offset_held_deg, 90.0)) << '\n';
    }
    g << "EOD\n";
  }
  const double period_ms = schedules.empty() ? 10 : schedules[0].second.period_s * 1e3;
  g << "set multiplot layout 2,3 title "
    << process::GnuplotQuote("what the sampled loop tolerates over speed (T = " + Num(period_ms) +
                             " ms, frozen speed; riderless-gains check's robustness)")
    << "\nset grid\nset xlabel 'v (m/s)'\nset key top left box opaque\n";
  g << "set title 'speed read r·v: the largest r it stays stable with'\nset ylabel 'r_{max}'\n"
    << "set yrange [1:*]\nset arrow 1 from graph 0, first 1.1 to graph 1, first 1.1 nohead dt 3 lw 2 lc rgb '#888888'\n"
    << "set label 1 'a 10 % error' at graph 0.62, first 1.107 tc rgb '#555555'\n"
    << Panel(schedules.size(), 2, "r_{max}") << "\nunset arrow 1\nunset label 1\n";
  g << "set title 'disk margin at the plant input'\nset ylabel 'α (gain and phase together)'\n"
    << "set yrange [0:*]\n" << Panel(schedules.size(), 3, "α") << "\n";
  g << "set title 'initial roll recovered under the actuator limit'\nset ylabel 'φ_0 (deg)'\n"
    << "set arrow 2 from graph 0, first 2.25 to graph 1, first 2.25 nohead dt 3 lw 2 lc rgb '#888888'\n"
    << "set label 2 'the paper''s −2.25°' at graph 0.55, first 3.2 tc rgb '#555555'\n"
    << Panel(schedules.size(), 5, "simulated", 4, "proved bound") << "\nunset arrow 2\nunset label 2\n";
  g << "set title 'model error: gravity term up to (solid), v² stiffness term down to (dashed)'\n"
    << "set ylabel 'factor on the term'\nset yrange [0:*]\n"
    << "set arrow 3 from graph 0, first 1 to graph 1, first 1 nohead dt 3 lw 2 lc rgb '#888888'\n"
    << Panel(schedules.size(), 6, "gravity", 7, "stiffness") << "\nunset arrow 3\n";
  g << "set title 'roll offset in the state the actuator holds (beyond: it falls)'\n"
    << "set ylabel 'offset (deg, at most 90 drawn)'\nset logscale y\nset yrange [*:*]\n"
    << Panel(schedules.size(), 8, "held") << "\nunset logscale y\n";
  g << "unset multiplot\n";
  return g.str();
}

void PlotRobustness(const std::vector<NamedRobustness>& schedules, const std::string& path) {
  process::RunGnuplot(RobustnessPlotScript(schedules, path), "--plot " + path);
}

}  // namespace riderless::gains
