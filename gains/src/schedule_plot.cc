#include "riderless/gains/schedule_plot.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "riderless/process/gnuplot.h"

namespace riderless::gains {
namespace {

std::string Num(double x) {
  if (!std::isfinite(x)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// The fifth panel, when the check carries the delay margin (delay_margin.h): the largest
// constant command delay at each grid speed, with one period for scale, and on the right axis
// the run of lost commands the loop recovers from. Figures beyond their caps are not drawn.
// The key goes in the empty sixth cell of the 3×2 layout, where it hides no curve.
std::string DelayMarginPanel(const CheckReport& r, const std::vector<MeasuredLatency>& measured) {
  std::ostringstream g;
  g << "$margin << EOD\n";
  for (const DelayMarginAt& m : r.delay_margin) {
    g << Num(m.v) << ' ' << (m.delay_ms ? Num(*m.delay_ms) : "NaN") << ' '
      << (m.lost_periods ? Num(*m.lost_periods) : "NaN") << '\n';
  }
  // Each run's latency as a bar over the speeds it went through, on the margin's axis.
  std::string runs;
  for (std::size_t i = 0; i < measured.size(); ++i) {
    const MeasuredLatency& m = measured[i];
    if (m.label.empty() || !(m.latency_ms >= 0)) continue;  // a run that measured none
    g << "EOD\n$run" << i << " << EOD\n"
      << Num(m.v_min) << ' ' << Num(m.latency_ms) << '\n' << Num(m.v_max) << ' ' << Num(m.latency_ms) << '\n';
    runs += ", $run" + std::to_string(i) + " using 1:2 with linespoints lw 4 pt 5 ps 0.6 lc rgb '" +
            (i % 2 == 0 ? "#2ca02c" : "#9467bd") + "' title " + process::GnuplotQuote(m.label);
  }
  const DelayMarginOptions& o = r.delay_margin_options;
  g << "EOD\n"
    << "set label 9 " << process::GnuplotQuote("lost commands: −1 where it falls with none lost; beyond " +
                                                Num(o.max_lost_periods) + " not drawn")
    << " at screen 0.535, screen 0.17\n"
    << "set title " << process::GnuplotQuote(
           "delay margin and lost commands over v (T = " + Num(o.period_s * 1e3) + " ms, φ0 = " +
           Num(o.phi0_deg) + "°)")
    << "\nset xlabel 'v (m/s)'\nset ylabel 'delay margin (ms)'\nset yrange [0:*]\n"
    << "set y2label 'lost commands (periods)'\nset y2tics\nset y2range [-2:*]\nset key at screen 0.53, screen 0.25 left top box Left reverse\n"
    << "plot $margin using 1:2 with linespoints lw 2 pt 7 ps 0.4 lc rgb '#1f77b4' title 'delay margin (ms)', "
    << Num(o.period_s * 1e3) << " with lines dt 3 lw 2 lc rgb '#888888' title 'one period', "
    << "$margin using 1:3 axes x1y2 with steps lw 2 lc rgb '#d62728' title 'lost commands in a row recovered from (right axis)'"
    << runs << "\n"
    << "unset y2tics\nunset y2label\nunset label 9\n";
  return g.str();
}

}  // namespace

std::string SchedulePlotScript(const GainSchedule& s, const CheckReport& r, const std::string& path,
                               const std::vector<MeasuredLatency>& measured) {
  std::ostringstream g;
  const bool margin = !r.delay_margin.empty();
  g << process::GnuplotTerminal(path, 1400, margin ? 1450 : 1000, "--plot " + path);
  // The check's fine grid: K(v) as the controller evaluates it, the worst damping and the
  // largest |λ|, and every closed-loop pole with its speed (the colour).
  g << "$fine << EOD\n";
  for (const auto& x : r.samples) {
    g << Num(x.v) << ' ' << Num(x.K(0)) << ' ' << Num(x.K(1)) << ' ' << Num(x.K(2)) << ' '
      << Num(x.K(3)) << ' ' << Num(x.min_damping) << ' ' << Num(x.max_abs_lambda) << ' '
      << (x.passed() ? 1 : 0) << '\n';
  }
  g << "EOD\n$grid << EOD\n";
  for (std::size_t j = 0; j < s.speeds.size(); ++j) {
    g << Num(s.speeds[j]) << ' ' << Num(s.K[j](0)) << ' ' << Num(s.K[j](1)) << ' '
      << Num(s.K[j](2)) << ' ' << Num(s.K[j](3)) << '\n';
  }
  g << "EOD\n$poles << EOD\n";
  for (const auto& x : r.samples) {
    const Eigen::Matrix4d acl = s.model.A(x.v) + s.model.B() * x.K;
    Eigen::EigenSolver<Eigen::Matrix4d> es(acl, false);
    for (int i = 0; i < 4; ++i) {
      g << Num(es.eigenvalues()(i).real()) << ' ' << Num(es.eigenvalues()(i).imag()) << ' '
        << Num(x.v) << '\n';
    }
  }
  g << "EOD\n";
  const double zeta = r.zeta, radius = r.disk_radius;
  const double lo = s.certified_range[0], hi = s.certified_range[1];
  g << "set multiplot layout " << (margin ? "3,2" : "2,2") << " title "
    << process::GnuplotQuote("gain schedule " + s.schedule_id + " (model " + s.model.name() +
                             ", certified " + Num(lo) + "–" + Num(hi) + " m/s)")
    << " font ',14'\n"
    << "set grid lc rgb '#dddddd'\nset key top right opaque box\nset lmargin 10\n";
  // K(v), as Figs. 12 and 16 (u = K·x here; the paper plots u = −K·x, so its signs flip).
  g << "set title 'gains K(v), u = K·x (the paper plots u = -K·x: signs flip; cf. Figs. 12, 16)'\n"
    << "set xlabel 'v (m/s)'\nset ylabel 'gain'\n"
    << "set arrow 1 from " << lo << ", graph 0 to " << lo << ", graph 1 nohead dt 3 lc rgb '#888888'\n"
    << "set arrow 2 from " << hi << ", graph 0 to " << hi << ", graph 1 nohead dt 3 lc rgb '#888888'\n"
    << "plot $fine using 1:2 with lines lw 3 lc rgb '#1f77b4' title 'k_{/Symbol f} (N·m/rad)', "
    << "$fine using 1:3 with lines lw 2 dt 4 lc rgb '#2ca02c' title 'k_{/Symbol d} (N·m/rad)', "
    << "$fine using 1:4 with lines lw 1 lc rgb '#d62728' title 'k_{d{/Symbol f}/dt} (N·m·s/rad)', "
    << "$fine using 1:5 with lines lw 2 dt 2 lc rgb '#9467bd' title 'k_{d{/Symbol d}/dt} (N·m·s/rad)', "
    << "$grid using 1:2 with points pt 7 ps 0.5 lc rgb '#1f77b4' title 'design grid'\n"
    << "unset arrow 1\nunset arrow 2\n";
  // The poles against the design region, as Fig. 5: inside the sector |arg(−λ)| ≤ acos ζ
  // and the disk |λ| ≤ r.
  const double theta = std::acos(zeta);
  // The region's edge: from the origin out along the sector's upper edge, round the disk's
  // arc, back along the lower edge.
  g << "$region << EOD\n0 0\n";
  for (int k = 0; k <= 60; ++k) {
    const double a = M_PI - theta + 2 * theta * k / 60.0;
    g << Num(radius * std::cos(a)) << ' ' << Num(radius * std::sin(a)) << '\n';
  }
  g << "0 0\nEOD\n";
  g << "set title " << process::GnuplotQuote("closed-loop poles over v (cf. Fig. 5) in the design region: damping ≥ " +
                                                 Num(zeta) + ", |λ| ≤ " + Num(radius) + " rad/s")
    << "\nset xlabel 'Re {/Symbol l} (1/s)'\nset ylabel 'Im {/Symbol l} (1/s)'\n"
    << "set key bottom left opaque box\n"
    << "set size ratio -1\nset xrange [" << -1.1 * radius << ":" << 0.1 * radius << "]\n"
    << "set yrange [" << -1.1 * radius << ":" << 1.1 * radius << "]\n"
    << "set palette defined (0 '#440154', 1 '#31688e', 2 '#35b779', 3 '#fde725')\n"
    << "set cblabel 'v (m/s)'\nset cbrange [" << lo << ":" << hi << "]\nset colorbox\n"
    << "plot $region using 1:2 with filledcurves closed fc rgb '#e6f4ea' fs solid 1.0 title 'design region', "
    << "$region using 1:2 with lines lw 1.5 lc rgb '#2ca02c' notitle, "
    << "$poles using 1:2:3 with points pt 7 ps 0.45 lc palette title 'poles of A(v)+B·K(v)'\n"
    << "unset colorbox\nset size noratio\nset xrange [*:*]\nset yrange [*:*]\nset key top right opaque box\n";
  // Worst damping and largest |λ| over v against ζ and r.
  g << "set title 'worst damping ratio over v (design: ≥ " << Num(zeta) << ")'\n"
    << "set xlabel 'v (m/s)'\nset ylabel 'min_i -Re {/Symbol l}_i / |{/Symbol l}_i|'\nset yrange [0:1.05]\n"
    << "plot $fine using 1:6 with lines lw 2 lc rgb '#1f77b4' notitle, "
    << zeta << " with lines dt 2 lw 2 lc rgb '#d62728' title '{/Symbol z} = " << Num(zeta) << "'\n";
  g << "set title 'largest |{/Symbol l}| over v (design: ≤ " << Num(radius) << " rad/s)'\n"
    << "set ylabel 'max_i |{/Symbol l}_i| (rad/s)'\nset yrange [0:" << 1.15 * radius << "]\n"
    << "plot $fine using 1:7 with lines lw 2 lc rgb '#1f77b4' notitle, "
    << radius << " with lines dt 2 lw 2 lc rgb '#d62728' title 'r = " << Num(radius) << " rad/s'\n";
  if (margin) g << DelayMarginPanel(r, measured);
  g << "unset multiplot\n";
  return g.str();
}

void PlotSchedule(const GainSchedule& s, const CheckReport& r, const std::string& path,
                  const std::vector<MeasuredLatency>& measured) {
  process::RunGnuplot(SchedulePlotScript(s, r, path, measured), "--plot " + path);
}

}  // namespace riderless::gains
