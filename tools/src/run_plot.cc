#include "run_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "riderless/process/gnuplot.h"

namespace riderless::tools {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// gnuplot reads "NaN" as a missing point (a gap in a line).
std::string Cell(double x) {
  if (!std::isfinite(x)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// The paper's points on a panel: black rings, and their words beside them.
std::string Paper(const RunPlotOptions& o, PaperPoint::Panel panel) {
  bool any = false;
  for (const auto& p : o.paper) any = any || p.panel == panel;
  if (!any) return "";
  const std::string block = "$paper" + std::to_string(panel);
  return ", " + block + " using 1:2 with points pt 6 ps 2.2 lw 2 lc rgb 'black' title 'the paper', " + block +
         " using 1:2:3 with labels left offset 1.6,0.6 font ',9' tc rgb 'black' notitle";
}

// A record as a gnuplot data block: t, φ (deg), δ (deg), T_δ commanded, applied, v, T_φ, latency (ms).
void DataBlock(const plant::Record& record, const std::string& name, std::ostringstream& g) {
  // At most ~6000 points per curve: a picture of a long run stays small and quick to draw.
  const std::size_t step = std::max<std::size_t>(1, record.rows.size() / 6000);
  g << name << " << EOD\n";
  for (std::size_t i = 0; i < record.rows.size(); i += step) {
    const auto& r = record.rows[i];
    g << Cell(r.t) << ' ' << Cell(r.phi * kDeg) << ' ' << Cell(r.delta * kDeg) << ' '
      << Cell(r.u_cmd) << ' ' << Cell(r.u_applied) << ' ' << Cell(r.v) << ' ' << Cell(r.t_phi)
      << ' ' << Cell(r.latency_us / 1e3) << '\n';
  }
  g << "EOD\n";
}

// The curve of column `col` of the first run (titled with its label when a second run is
// drawn) and, if there is one, of the second run, dashed.
std::string Curves(const RunPlotOptions& o, int col, const char* color, const char* color2) {
  std::ostringstream c;
  c << "$run using 1:" << col << " with lines lw 2 lc rgb '" << color << "' ";
  if (o.second == nullptr) return c.str() + "notitle";
  c << "title " << process::GnuplotQuote(o.first_label) << ", $run2 using 1:" << col
    << " with lines lw 2 dt 2 lc rgb '" << color2 << "' title " << process::GnuplotQuote(o.second_label);
  return c.str();
}

}  // namespace

std::string RunPlotScript(const plant::Record& record, const std::string& path,
                          const RunPlotOptions& o) {
  std::ostringstream g;
  g << process::GnuplotTerminal(path, o.width, o.height, "plot " + path);
  if (record.rows.empty()) throw std::invalid_argument("plot " + path + ": the record has no rows");
  // A missed period is never thinned away: it is drawn from its own block.
  DataBlock(record, "$run", g);
  if (o.second != nullptr) {
    if (o.second->rows.empty()) throw std::invalid_argument("plot " + path + ": the second record has no rows");
    DataBlock(*o.second, "$run2", g);
  }
  g << "$missed << EOD\n";
  std::size_t missed = 0;
  for (const auto& r : record.rows) {
    if (r.command == plant::CommandSample::Status::kFresh) continue;
    ++missed;
    g << Cell(r.t) << ' ' << Cell(o.period_ms) << '\n';
  }
  if (missed == 0) g << "NaN NaN\n";
  g << "EOD\n";
  // The paper's stated values, one block per panel.
  for (const auto panel : {PaperPoint::kRoll, PaperPoint::kSpeed, PaperPoint::kTorque}) {
    g << "$paper" << panel << " << EOD\n";
    int n = 0;
    for (const auto& p : o.paper) {
      if (p.panel != panel) continue;
      g << Cell(p.t) << ' ' << Cell(p.y) << " \"" << p.label << "\"\n";
      ++n;
    }
    if (n == 0) g << "NaN NaN \"\"\n";
    g << "EOD\n";
  }
  const double t0 = record.rows.front().t, t1 = std::max(record.rows.back().t, t0 + 1e-3);
  g << "set multiplot layout 3,2 title " << process::GnuplotQuote(o.title) << " font ',14'\n"
    << "set grid lc rgb '#dddddd'\nset border lc rgb '#555555'\n"
    << "set xrange [" << t0 << ":" << t1 << "]\nset xlabel 't (s)'\nset xzeroaxis lt -1 lc rgb '#999999'\n"
    << "set lmargin 10\nset rmargin 3\n";
  // Roll and steer, as the paper's Figs. 8–13 (degrees).
  // A key only where a panel has more than one curve (an empty one still draws its box).
  const char* key = "set key top right opaque box\n";
  // Two runs of a stable experiment: they start from the top left and settle to zero, so
  // the bottom right is where a key hides nothing.
  const char* low_key = "set key bottom right opaque box\n";
  const std::string solo = "unset key\n";
  const auto key_if = [&](PaperPoint::Panel panel) {
    if (o.second != nullptr) return std::string(low_key);
    for (const auto& p : o.paper) {
      if (p.panel == panel) return std::string(key);
    }
    return solo;
  };
  g << key_if(PaperPoint::kRoll) << "set title 'roll angle {/Symbol f}'\nset ylabel '{/Symbol f} (deg)'\n"
    << "plot " << Curves(o, 2, "#1f77b4", "#ff7f0e") << Paper(o, PaperPoint::kRoll) << "\n";
  g << (o.second ? low_key : solo.c_str()) << "set title 'steering angle {/Symbol d}'\nset ylabel '{/Symbol d} (deg)'\n"
    << "plot " << Curves(o, 3, "#2ca02c", "#8c564b") << "\n";
  // The torque against the actuator's limit: how close to saturation the law runs.
  const double lim = o.torque_limit;
  g << (o.second ? low_key : key) << "set title 'steering torque T_{/Symbol d} (limit ±" << Cell(lim) << " N·m)'\n"
    << "set ylabel 'T_{/Symbol d} (N·m)'\n"
    << "set yrange [" << -1.25 * lim << ":" << 1.25 * lim << "]\n"
    << "plot $run using 1:5 with lines lw 2 lc rgb '#d62728' title "
    << process::GnuplotQuote(o.second ? "applied, " + o.first_label : std::string("applied")) << ", "
    << (o.second ? "$run2 using 1:5 with lines lw 2 dt 2 lc rgb '#9467bd' title " +
                       process::GnuplotQuote("applied, " + o.second_label) + ", "
                 : std::string())
    << "$run using 1:4 with lines lw 1 dt 3 lc rgb '#444444' title 'commanded', "
    << lim << " with lines dt 2 lw 1.5 lc rgb '#ff7f0e' title '±limit', "
    << -lim << " with lines dt 2 lw 1.5 lc rgb '#ff7f0e' notitle" << Paper(o, PaperPoint::kTorque) << "\n"
    << "set yrange [*:*]\n";
  g << (o.second ? std::string(key) : key_if(PaperPoint::kSpeed)) << "set title 'speed v'\nset ylabel 'v (m/s)'\n"
    << "plot " << Curves(o, 6, "#9467bd", "#17becf") << Paper(o, PaperPoint::kSpeed) << "\n";
  g << solo << "set title 'roll disturbance T_{/Symbol f}'\nset ylabel 'T_{/Symbol f} (N·m)'\n"
    << "plot $run using 1:7 with lines lw 2 lc rgb '#8c564b' notitle\n";
  g << key << "set title 'command latency (plant clock; " << missed << " missed of " << record.rows.size()
    << " periods)'\nset ylabel 'latency (ms)'\nset logscale y\n"
    << "set yrange [0.01:" << 3 * o.period_ms << "]\n"
    << "plot $run using 1:8 with points pt 7 ps 0.25 lc rgb '#17becf' title 'latency', "
    << o.period_ms << " with lines dt 2 lw 1.5 lc rgb '#d62728' title 'period "
    << Cell(o.period_ms) << " ms', "
    << "$missed using 1:2 with points pt 2 ps 1.2 lw 2 lc rgb '#d62728' title 'missed'\n"
    << "unset logscale y\nunset multiplot\n";
  return g.str();
}

std::string PictureFile(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".png" || ext == ".svg" ? "" : "'" + path + "': a picture's name must end in .png or .svg";
}

void PlotRun(const plant::Record& record, const std::string& path, const RunPlotOptions& o) {
  process::RunGnuplot(RunPlotScript(record, path, o), "plot " + path);
}

}  // namespace riderless::tools
