#include "riderless/bench/report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "riderless/input/environment.h"
#include "riderless/process/child_process.h"

namespace riderless::bench {
namespace {

using nlohmann::ordered_json;

constexpr double kLatencyTargetRatio = 1.5;  // issue 6: p99 within 1.5x ddsperf's round trip
constexpr double kJitterTargetRatio = 2.0;   // p99 within 2x cyclictest's
// Issue 16: p50 within 1.1x the same vendors' raw round trip and 1.2x ddsperf's, p99 within
// 1.5x the raw one.
constexpr double kRawP50TargetRatio = 1.1;
constexpr double kDdsperfP50TargetRatio = 1.2;
constexpr double kRawP99TargetRatio = 1.5;

ordered_json Within(const ordered_json& ratio, double target) {
  return ratio.is_null() ? ordered_json(nullptr) : ordered_json(ratio.get<double>() <= target);
}

ordered_json Ratio(double num, const std::optional<BaselineFigures>& base, double BaselineFigures::*field) {
  if (!base || (*base).*field <= 0) return nullptr;
  return std::round(num / ((*base).*field) * 1000) / 1000;
}

// `raw`: the raw-API floor of this run's pairing (nullopt for pooled figures).
ordered_json FiguresWithRatios(const Figures& f, const Baselines& b, bool histograms,
                               const std::optional<BaselineFigures>& raw = std::nullopt) {
  ordered_json j = f.ToJson(histograms);
  const auto& dp = b.ddsperf.figures;
  const auto& ct = b.cyclictest.figures;
  const double lat50 = f.latency_us.Percentile(0.5), lat99 = f.latency_us.Percentile(0.99);
  const double jit99 = f.jitter_us.Percentile(0.99), jitmax = f.jitter_us.Max();
  ordered_json r;
  r["latency_p50_to_ddsperf_rtt_p50"] = f.latency_us.empty() ? nullptr : Ratio(lat50, dp, &BaselineFigures::p50);
  r["latency_p99_to_ddsperf_rtt_p99"] = f.latency_us.empty() ? nullptr : Ratio(lat99, dp, &BaselineFigures::p99);
  r["latency_p50_to_raw_rtt_p50"] = f.latency_us.empty() ? nullptr : Ratio(lat50, raw, &BaselineFigures::p50);
  r["latency_p99_to_raw_rtt_p99"] = f.latency_us.empty() ? nullptr : Ratio(lat99, raw, &BaselineFigures::p99);
  r["jitter_p99_to_cyclictest_p99"] = f.jitter_us.empty() ? nullptr : Ratio(jit99, ct, &BaselineFigures::p99);
  r["jitter_max_to_cyclictest_max"] = f.jitter_us.empty() ? nullptr : Ratio(jitmax, ct, &BaselineFigures::max);
  j["ratios"] = r;
  ordered_json meets;
  meets["zero_deadline_misses"] = f.deadline_misses == 0;
  meets["latency_p99_within_1_5x_ddsperf"] =
      r["latency_p99_to_ddsperf_rtt_p99"].is_null()
          ? ordered_json(nullptr)
          : ordered_json(r["latency_p99_to_ddsperf_rtt_p99"].get<double>() <= kLatencyTargetRatio);
  meets["jitter_p99_within_2x_cyclictest"] =
      r["jitter_p99_to_cyclictest_p99"].is_null()
          ? ordered_json(nullptr)
          : ordered_json(r["jitter_p99_to_cyclictest_p99"].get<double>() <= kJitterTargetRatio);
  meets["latency_p50_within_1_1x_raw"] = Within(r["latency_p50_to_raw_rtt_p50"], kRawP50TargetRatio);
  meets["latency_p50_within_1_2x_ddsperf"] =
      Within(r["latency_p50_to_ddsperf_rtt_p50"], kDdsperfP50TargetRatio);
  meets["latency_p99_within_1_5x_raw"] = Within(r["latency_p99_to_raw_rtt_p99"], kRawP99TargetRatio);
  j["meets_targets"] = meets;
  return j;
}

// The raw-API floor measured for `pairing`, if any.
std::optional<BaselineFigures> RawFloorOf(const Baselines& b, const std::string& pairing) {
  const auto raw = b.raw.find(pairing);
  return raw != b.raw.end() ? raw->second.figures : std::nullopt;
}

// Pooled runs have no one raw floor (each pairing has its own): a raw-floor target is met
// when every ping-pong run meets it against its own pairing's floor; null when none was
// measured.
void PoolRawTargets(const ordered_json& run_list, ordered_json* meets) {
  for (const char* key : {"latency_p50_within_1_1x_raw", "latency_p99_within_1_5x_raw"}) {
    ordered_json all = nullptr;
    for (const auto& r : run_list) {
      if (r["kind"] != "ping-pong" || r["meets_targets"][key].is_null()) continue;
      all = (all.is_null() || all.get<bool>()) && r["meets_targets"][key].get<bool>();
    }
    (*meets)[key] = all;
  }
}

ordered_json BaselineJson(const Baselines& b) {
  ordered_json j;
  j["ddsperf_rtt_us"] = ToJson(b.ddsperf.figures);
  j["cyclictest_us"] = ToJson(b.cyclictest.figures);
  auto detail = [&](const BaselineResult& r) {
    ordered_json d;
    d["available"] = r.figures.has_value();
    d["reason"] = b.ran ? (r.figures ? ordered_json(nullptr) : ordered_json(r.error))
                        : ordered_json("not run (--no-baselines)");
    d["command"] = r.command;
    d["note"] = r.note;
    return d;
  };
  j["ddsperf"] = detail(b.ddsperf);
  j["cyclictest"] = detail(b.cyclictest);
  ordered_json raw_figures = ordered_json::object(), raw_detail = ordered_json::object();
  for (const auto& [pairing, result] : b.raw) {
    raw_figures[pairing] = ToJson(result.figures);
    raw_detail[pairing] = detail(result);
  }
  j["raw_rtt_us"] = raw_figures;
  j["raw"] = raw_detail;
  return j;
}

// How a run is named in the CSV and the picture: the pairing, after the kind for loop runs.
std::string Label(const Measurement& m) {
  return m.kind == "ping-pong" ? m.pairing : m.kind + " " + m.pairing;
}

std::string Escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

// The gnuplot terminal for the extension (.html draws an SVG first) and the file it draws to.
void WriteTerminal(std::ostream& g, const std::string& ext, const std::string& image) {
  g << (ext == "png" ? "set terminal pngcairo size 1400,1000 font 'sans,10'\n"
                     : "set terminal svg size 1400,1000 dynamic font 'sans,10'\n");
  g << "set output \"" << Escape(image) << "\"\n";
}

// Run `r`'s data blocks of one distribution (`which`: 0 latency, 1 jitter): its histogram
// `$h<which>_<r>` and its percentile curve `$p<which>_<r>`.
void WriteDistributionBlocks(std::ostream& g, const Distribution& d, int which, std::size_t r) {
  const Histogram h = which == 0 ? d.MakeHistogram(1, 1e6, 20) : d.MakeHistogram(0.1, 1e6, 20);
  g << "$h" << which << "_" << r << " << EOD\n";
  for (std::size_t i = 0; i < h.counts.size(); ++i) {
    g << std::sqrt(h.edges_us[i] * h.edges_us[i + 1]) << " " << h.counts[i] << "\n";
  }
  if (h.counts.empty()) g << "1 0\n";
  g << "EOD\n";
  // Percentile curve: x = 1/(1-q) ("nines"), y = value; thinned to ~400 points.
  std::vector<double> sorted = d.samples();
  std::sort(sorted.begin(), sorted.end());
  g << "$p" << which << "_" << r << " << EOD\n";
  const std::size_t n = sorted.size();
  for (std::size_t k = 0; k < 400 && n > 1; ++k) {
    const double q = 1.0 - std::pow(10.0, -4.0 * static_cast<double>(k) / 399.0);
    const auto idx =
        std::min(n - 1, static_cast<std::size_t>(std::ceil(q * static_cast<double>(n))));
    g << 1.0 / std::max(1e-6, 1.0 - q) << " " << sorted[idx] << "\n";
  }
  if (n <= 1) g << "1 0\n";
  g << "EOD\n";
}

// Run `r`'s latency over the run, `$t_<r>`: cycle index and latency of the answered cycles,
// thinned to under 10000 points.
void WriteTimelineBlock(std::ostream& g, const Measurement& m, std::size_t r) {
  g << "$t_" << r << " << EOD\n";
  const auto& cy = m.cycles;
  const std::size_t step = std::max<std::size_t>(1, cy.size() / 5000);
  for (std::size_t i = 0; i < cy.size(); i += step) {
    if (cy[i].answered_ns >= 0) {
      g << i << " " << static_cast<double>(cy[i].answered_ns - cy[i].sent_ns) / 1e3 << "\n";
    }
  }
  if (cy.empty() || Figures::Of(m).latency_us.empty()) g << "0 NaN\n";
  g << "EOD\n";
}

// Data blocks: per run, the latency and jitter histograms, sorted samples for percentile
// curves, and the latency over the run.
void WriteDataBlocks(std::ostream& g, const std::vector<Measurement>& runs,
                     const std::vector<Figures>& figs) {
  for (std::size_t r = 0; r < runs.size(); ++r) {
    WriteDistributionBlocks(g, figs[r].latency_us, 0, r);
    WriteDistributionBlocks(g, figs[r].jitter_us, 1, r);
    WriteTimelineBlock(g, runs[r], r);
  }
}

// Marks `v`, if it is a number, on the current panel: a dashed line with a label, vertical
// at x = v or horizontal at y = v.
void Mark(std::ostream& g, const ordered_json& v, const char* label, const char* color,
          bool vertical) {
  if (!v.is_number()) return;
  const double x = v.get<double>();
  if (vertical) {
    g << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead dt 2 lw 1.5 lc rgb '"
      << color << "'\n";
    g << "set label \"" << label << "\" at " << x
      << ", graph 0.03 left rotate by 90 offset -0.6,0 tc rgb '" << color << "' font ',9'\n";
  } else {
    g << "set arrow from graph 0, first " << x << " to graph 1, first " << x
      << " nohead dt 2 lw 1.5 lc rgb '" << color << "'\n";
    g << "set label \"" << label << "\" at graph 0.01, first " << x << " offset 0,0.6 tc rgb '"
      << color << "' font ',9'\n";
  }
}

// What the panels' axes share: the latency and jitter ranges ("[lo:hi]") and the deadline.
struct PlotAxes {
  std::string lat_range, jit_range;
  double period_us;
};

// Ranges that always show the deadline and the baselines next to the data.
PlotAxes MakeAxes(const std::vector<Measurement>& runs, const std::vector<Figures>& figs,
                  const ordered_json& report) {
  const double period_us = runs.empty() ? 10000 : static_cast<double>(runs[0].period_ns) / 1e3;
  double lat_lo = period_us, lat_hi = period_us, jit_lo = 1e9, jit_hi = 1;
  for (const Figures& f : figs) {
    if (!f.latency_us.empty()) {
      lat_lo = std::min(lat_lo, f.latency_us.Min());
      lat_hi = std::max(lat_hi, f.latency_us.Max());
    }
    if (!f.jitter_us.empty()) {
      jit_lo = std::min(jit_lo, f.jitter_us.Min());
      jit_hi = std::max(jit_hi, f.jitter_us.Max());
    }
  }
  for (const char* k : {"ddsperf_rtt_us", "cyclictest_us"}) {
    if (!report["baseline"].contains(k) || !report["baseline"][k].is_object()) continue;
    for (const char* q : {"p50", "p99"}) {
      const double v = report["baseline"][k][q].get<double>();
      if (std::string(k) == "ddsperf_rtt_us") {
        lat_lo = std::min(lat_lo, v);
        lat_hi = std::max(lat_hi, v);
      } else {
        jit_lo = std::min(jit_lo, v);
        jit_hi = std::max(jit_hi, v);
      }
    }
  }
  lat_lo = std::max(0.1, lat_lo / 1.5);
  lat_hi *= 1.5;
  jit_lo = std::max(0.1, std::min(jit_lo, jit_hi) / 1.5);
  jit_hi *= 1.5;
  char lat_range[96], jit_range[96];
  std::snprintf(lat_range, sizeof lat_range, "[%g:%g]", lat_lo, lat_hi);
  std::snprintf(jit_range, sizeof jit_range, "[%g:%g]", jit_lo, jit_hi);
  return {lat_range, jit_range, period_us};
}

// The 2x2 layout, titled with the report's headline figures, and the settings all panels share.
void BeginMultiplot(std::ostream& g, const ordered_json& report) {
  std::ostringstream title;
  title << "riderless-bench: " << report.value("cycles", 0) << " cycles at "
        << report.value("period_ms", 0.0) << " ms; deadline misses "
        << report.value("deadline_misses", 0);
  g << "set multiplot layout 2,2 title \"" << Escape(title.str()) << "\" font ',13'\n";
  g << "set grid\nset key top right opaque box\nset logscale x\n";
}

// A panel's plot command: one curve per run from its data block `<block><r>`, drawn `style`.
void PlotRuns(std::ostream& g, const std::vector<Measurement>& runs, const char* block,
              const char* style) {
  g << "plot ";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    g << (r ? ", " : "") << block << r << " using 1:2 with " << style << " title '"
      << Label(runs[r]) << "'";
  }
  g << "\n";
}

// 1: latency histograms.
void PlotLatencyHistograms(std::ostream& g, const std::vector<Measurement>& runs,
                           const ordered_json& base, const PlotAxes& axes) {
  g << "set title 'state-to-command latency: histogram'\nset xlabel 'latency (µs)'\n"
       "set ylabel 'cycles'\nset logscale y\nset yrange [0.8:*]\nset xrange "
    << axes.lat_range << "\n";
  if (base.contains("ddsperf_rtt_us") && base["ddsperf_rtt_us"].is_object()) {
    Mark(g, base["ddsperf_rtt_us"]["p50"], "ddsperf RTT p50", "#555555", true);
    Mark(g, base["ddsperf_rtt_us"]["p99"], "ddsperf RTT p99", "#000000", true);
  }
  // The raw-API floor of the one pairing measured (with several, each has its own: the
  // report's table gives them).
  const auto is_ping_pong = [](const Measurement& m) { return m.kind == "ping-pong"; };
  const auto one = std::find_if(runs.begin(), runs.end(), is_ping_pong);
  if (std::count_if(runs.begin(), runs.end(), is_ping_pong) == 1 && base.contains("raw_rtt_us") &&
      base["raw_rtt_us"].contains(one->pairing) && base["raw_rtt_us"][one->pairing].is_object()) {
    Mark(g, base["raw_rtt_us"][one->pairing]["p50"], "raw-API RTT p50", "#1a7f37", true);
  }
  Mark(g, ordered_json(axes.period_us), "deadline", "#cc0000", true);
  PlotRuns(g, runs, "$h0_", "steps lw 2");
  g << "unset arrow\nunset label\n";
}

// 2: latency percentiles.
void PlotLatencyPercentiles(std::ostream& g, const std::vector<Measurement>& runs,
                            const ordered_json& base, const PlotAxes& axes) {
  g << "set title 'latency by percentile'\nset xlabel 'percentile'\nset ylabel 'latency (µs)'\n"
       "set logscale y\nset yrange "
    << axes.lat_range
    << "\nset xrange [1:10000]\n"
       "set xtics ('0' 1, '50' 2, '90' 10, '99' 100, '99.9' 1000, '99.99' 10000)\n";
  if (base.contains("ddsperf_rtt_us") && base["ddsperf_rtt_us"].is_object()) {
    Mark(g, base["ddsperf_rtt_us"]["p99"], "ddsperf RTT p99", "#000000", false);
  }
  Mark(g, ordered_json(axes.period_us), "deadline", "#cc0000", false);
  PlotRuns(g, runs, "$p0_", "lines lw 2");
  g << "unset arrow\nunset label\nset xtics autofreq\n";
}

// 3: jitter histograms.
void PlotJitterHistograms(std::ostream& g, const std::vector<Measurement>& runs,
                          const ordered_json& base, const PlotAxes& axes) {
  g << "set title 'loop period error (wake-up - scheduled): histogram'\nset xlabel 'jitter (µs)'\n"
       "set ylabel 'cycles'\nset logscale y\nset yrange [0.8:*]\nset xrange "
    << axes.jit_range << "\n";
  if (base.contains("cyclictest_us") && base["cyclictest_us"].is_object()) {
    Mark(g, base["cyclictest_us"]["p99"], "cyclictest p99", "#000000", true);
  }
  PlotRuns(g, runs, "$h1_", "steps lw 2");
  g << "unset arrow\nunset label\n";
}

// 4: latency over the run.
void PlotLatencyOverRun(std::ostream& g, const std::vector<Measurement>& runs,
                        const PlotAxes& axes) {
  g << "set title 'latency over the run'\nunset logscale x\nset xlabel 'cycle'\n"
       "set ylabel 'latency (µs)'\nset logscale y\nset yrange "
    << axes.lat_range << "\nset xrange [*:*]\n";
  Mark(g, ordered_json(axes.period_us), "deadline", "#cc0000", false);
  // --rounds: where each later round began (the same cycle in every pairing), so a shift in
  // the latency can be told from a change of round.
  if (!runs.empty()) {
    int round = 1;
    for (std::size_t i = 0; i < runs[0].cycles.size(); ++i) {
      if (!runs[0].cycles[i].starts_round) continue;
      const std::string label = "round " + std::to_string(++round);
      Mark(g, ordered_json(static_cast<double>(i)), label.c_str(), "#777777", true);
    }
  }
  PlotRuns(g, runs, "$t_", "points pt 7 ps 0.3");
  g << "unset arrow\nunset label\n";
}

// The whole gnuplot script drawing to `image`: the terminal, the data blocks and the four
// panels with the report's baselines and the deadline marked.
std::string PlotScript(const std::string& ext, const std::string& image,
                       const std::vector<Measurement>& runs, const ordered_json& report) {
  std::ostringstream g;
  WriteTerminal(g, ext, image);
  std::vector<Figures> figs;
  for (const auto& m : runs) figs.push_back(Figures::Of(m));
  WriteDataBlocks(g, runs, figs);
  const auto& base = report["baseline"];
  const PlotAxes axes = MakeAxes(runs, figs, report);
  BeginMultiplot(g, report);
  PlotLatencyHistograms(g, runs, base, axes);
  PlotLatencyPercentiles(g, runs, base, axes);
  PlotJitterHistograms(g, runs, base, axes);
  PlotLatencyOverRun(g, runs, axes);
  g << "unset multiplot\n";
  return g.str();
}

// Writes `script` to `script_path`, runs gnuplot on it and removes it again. Returns "" or
// why gnuplot did not draw.
std::string RunGnuplot(const std::string& gnuplot, const std::string& script_path,
                       const std::string& script) {
  {
    std::ofstream s(script_path);
    s << script;
  }
  std::string err;
  try {
    process::ChildProcess p({gnuplot, script_path});
    const int rc = p.Wait(std::chrono::seconds(60));
    if (rc != 0) {
      err = "gnuplot failed (exit " + std::to_string(rc) + "): " + p.Stderr().substr(0, 400);
    }
  } catch (const std::exception& e) {
    err = std::string("could not run gnuplot: ") + e.what();
  }
  ::unlink(script_path.c_str());
  return err;
}

// A figure in the HTML table: floats to one decimal, null as a dash, else as JSON.
std::string Cell(const ordered_json& v) {
  if (v.is_number_float()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", v.get<double>());
    return std::string(b);
  }
  return v.is_null() ? std::string("–") : v.dump();
}

// The HTML table of the headline figures, one row per run.
void WriteRunTable(std::ostream& html, const ordered_json& report) {
  html << "<table>\n"
          "<tr><th>pairing</th><th>cycles</th><th>misses</th><th>latency p50</th><th>p99</th>"
          "<th>p99.9</th><th>max</th><th>jitter p99</th><th>max</th><th>p99 / ddsperf</th>"
          "<th>jitter p99 / cyclictest</th></tr>\n";
  for (const auto& r : report["runs"]) {
    const std::string kind = r.value("kind", std::string("ping-pong"));
    html << "<tr><td>" << (kind == "ping-pong" ? "" : kind + " ")
         << r["pairing"].get<std::string>() << "</td><td>" << r["cycles"] << "</td><td>"
         << r["deadline_misses"] << "</td><td>" << Cell(r["latency_us"]["p50"]) << " µs</td><td>"
         << Cell(r["latency_us"]["p99"]) << " µs</td><td>" << Cell(r["latency_us"]["p99_9"])
         << " µs</td><td>" << Cell(r["latency_us"]["max"]) << " µs</td><td>"
         << Cell(r["jitter_us"]["p99"]) << " µs</td><td>" << Cell(r["jitter_us"]["max"])
         << " µs</td><td>" << Cell(r["ratios"]["latency_p99_to_ddsperf_rtt_p99"]) << "</td><td>"
         << Cell(r["ratios"]["jitter_p99_to_cyclictest_p99"]) << "</td></tr>\n";
  }
  html << "</table>\n";
}

// The HTML line under the table with the baselines' figures.
void WriteBaselineNote(std::ostream& html, const ordered_json& base) {
  auto figure = [&](const char* tool, const char* q) {
    return base[tool].is_object() ? base[tool][q] : ordered_json(nullptr);
  };
  html << "<p>Baselines: ddsperf round trip p50 " << Cell(figure("ddsperf_rtt_us", "p50"))
       << " µs, p99 " << Cell(figure("ddsperf_rtt_us", "p99"))
       << " µs (2 × what ddsperf prints); cyclictest p99 " << Cell(figure("cyclictest_us", "p99"))
       << " µs, max " << Cell(figure("cyclictest_us", "max")) << " µs.</p>\n";
}

// HTML: the SVG inline, with the headline figures as a table above it. Reads and removes the
// SVG gnuplot drew to `image`, writes the page to `path`; returns "" or why not.
std::string WriteHtml(const std::string& path, const std::string& image,
                      const ordered_json& report) {
  std::ifstream in(image);
  std::stringstream svg;
  svg << in.rdbuf();
  ::unlink(image.c_str());
  std::ofstream html(path);
  if (!html) return "--plot " + path + ": cannot write the file";
  html << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>riderless-bench</title>"
          "<style>body{font-family:sans-serif;margin:2em}"
          "td,th{padding:0.2em 0.8em;text-align:right}th{background:#eee}</style></head><body>\n"
          "<h1>riderless-bench</h1>\n";
  WriteRunTable(html, report);
  WriteBaselineNote(html, report["baseline"]);
  const std::string s = svg.str();
  const auto at = s.find("<svg");
  html << (at == std::string::npos ? s : s.substr(at)) << "\n</body></html>\n";
  return html ? "" : "--plot " + path + ": write failed";
}

}  // namespace

ordered_json MakeReport(const std::vector<Measurement>& runs, const Baselines& b,
                        const ordered_json& setup) {
  Figures pooled;
  ordered_json run_list = ordered_json::array();
  for (const auto& m : runs) {
    const Figures f = Figures::Of(m);
    pooled.Append(f);
    ordered_json r;
    r["kind"] = m.kind;
    r["pairing"] = m.pairing;
    r["ping_middleware"] = m.ping_middleware;
    r["pong_middleware"] = m.pong_middleware;
    r["discovery_s"] = std::round(m.discovery_s * 1000) / 1000;
    r["duplicates"] = m.duplicates;
    r["writes_dropped"] = m.writes_dropped;
    r.update(FiguresWithRatios(f, b, true, RawFloorOf(b, m.pairing)));
    r.update(m.extra);
    run_list.push_back(r);
  }
  ordered_json j;
  j["tool"] = "riderless-bench";
  j["format"] = "riderless.bench-report/1";
  if (runs.size() == 1) {
    j["pairing"] = runs[0].pairing;
  } else {
    j["pooled"] = true;
    ordered_json names = ordered_json::array();
    for (const auto& m : runs) names.push_back(m.pairing);
    j["pairings"] = names;
  }
  j.update(FiguresWithRatios(pooled, b, false,
                             runs.size() == 1 ? RawFloorOf(b, runs[0].pairing) : std::nullopt));
  if (runs.size() > 1) PoolRawTargets(run_list, &j["meets_targets"]);
  j["baseline"] = BaselineJson(b);
  j["clock"] = "CLOCK_MONOTONIC of the pinging process (it stands in for the plant): latency = "
               "command arrival - state sample time, jitter = wake-up - scheduled wake-up";
  j["setup"] = setup;
  j["runs"] = run_list;
  return j;
}

void WriteCsv(const std::string& path, const std::vector<Measurement>& runs) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("--csv " + path + ": cannot write the file");
  out << "pairing,cycle,scheduled_ms,jitter_us,latency_us,miss,skipped\n";
  char buf[160];
  for (const auto& m : runs) {
    const std::int64_t t0 = m.cycles.empty() ? 0 : m.cycles.front().scheduled_ns;
    for (std::size_t i = 0; i < m.cycles.size(); ++i) {
      const Cycle& c = m.cycles[i];
      if (c.skipped) {
        std::snprintf(buf, sizeof buf, "%s,%zu,%.6f,,,1,1\n", Label(m).c_str(), i,
                      static_cast<double>(c.scheduled_ns - t0) / 1e6);
        out << buf;
        continue;
      }
      const bool answered = c.answered_ns >= 0;
      const double lat = answered ? static_cast<double>(c.answered_ns - c.sent_ns) / 1e3 : 0;
      const bool miss = !answered || c.answered_ns - c.sent_ns > m.budget_ns;
      if (answered) {
        std::snprintf(buf, sizeof buf, "%s,%zu,%.6f,%.3f,%.3f,%d,0\n", Label(m).c_str(), i,
                      static_cast<double>(c.scheduled_ns - t0) / 1e6,
                      static_cast<double>(c.woke_ns - c.scheduled_ns) / 1e3, lat, miss ? 1 : 0);
      } else {
        std::snprintf(buf, sizeof buf, "%s,%zu,%.6f,%.3f,,1,0\n", Label(m).c_str(), i,
                      static_cast<double>(c.scheduled_ns - t0) / 1e6,
                      static_cast<double>(c.woke_ns - c.scheduled_ns) / 1e3);
      }
      out << buf;
    }
  }
  if (!out) throw std::runtime_error("--csv " + path + ": write failed");
}

std::string WritePlot(const std::string& path, const std::vector<Measurement>& runs,
                      const ordered_json& report) {
  const auto dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  if (ext != "png" && ext != "svg" && ext != "html") {
    return "--plot " + path + ": the extension must be .png, .svg or .html";
  }
  const std::string gnuplot = input::FindOnPath("gnuplot");
  if (gnuplot.empty()) return "gnuplot not found on PATH (Debian package gnuplot-nox)";

  const std::string image = ext == "html" ? path + ".svg.tmp" : path;
  const std::string err =
      RunGnuplot(gnuplot, path + ".gp.tmp", PlotScript(ext, image, runs, report));
  if (!err.empty() || ext != "html") return err;
  return WriteHtml(path, image, report);
}

}  // namespace riderless::bench
