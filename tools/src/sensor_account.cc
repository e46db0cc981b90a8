#include "sensor_account.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "riderless/plant/scenario.h"
#include "riderless/process/gnuplot.h"
#include "slap_account.h"

namespace riderless::tools {
namespace {

constexpr double kDeg = 180.0 / M_PI;  // rad → degrees

void RequireEstimate(const plant::Record& record, const char* what) {
  if (!record.estimate) {
    throw std::invalid_argument(std::string(what) +
                                ": the record has no estimate columns (record it with "
                                "--record-estimate, and --sensors for the estimator's)");
  }
  if (record.rows.empty()) throw std::invalid_argument(std::string(what) + ": the record has no rows");
}

// Running sums of one signal: rms and largest magnitude.
struct Spread {
  double sum2 = 0.0, max_abs = 0.0;
  std::size_t n = 0;
  void Add(double x) {
    if (!std::isfinite(x)) return;
    sum2 += x * x;
    max_abs = std::max(max_abs, std::abs(x));
    ++n;
  }
  double Rms() const { return n ? std::sqrt(sum2 / static_cast<double>(n)) : NAN; }
};

// gnuplot reads "NaN" as a missing point.
std::string Cell(double x) {
  if (!std::isfinite(x)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

}  // namespace

SensorRunStats MeasureSensorRun(const plant::Record& record, double settle_s, double late_s) {
  RequireEstimate(record, "the sensor run");
  const auto& rows = record.rows;
  SensorRunStats s;
  s.settle_s = settle_s;
  s.late_s = late_s;
  s.t_end = rows.back().t;
  s.phi0_deg = rows.front().phi * kDeg;
  s.phi_final_deg = rows.back().phi * kDeg;
  s.bias_start_deg_s = rows.front().gyro_bias * kDeg;
  s.bias_end_deg_s = rows.back().gyro_bias * kDeg;
  s.bias_error_end_deg_s = (rows.back().gyro_bias_hat - rows.back().gyro_bias) * kDeg;
  s.max_phi_after_late_deg = s.t_end >= late_s ? 0.0 : NAN;
  // A run that ended before settle_s has no figures "after settling" (NaN, null in JSON).
  const bool settled = s.t_end >= settle_s;
  if (!settled) s.max_phi_after_settle_deg = NAN;
  const plant::RecordRow* at_settle = &rows.front();
  Spread error, rate, steer_rate, bias_late;
  double late_sum = 0.0;
  std::size_t late_n = 0;
  for (const auto& r : rows) {
    const double e = (r.phi_hat - r.phi) * kDeg;
    error.Add(e);
    rate.Add((r.phi_dot_hat - r.phi_dot) * kDeg);
    steer_rate.Add((r.delta_dot_hat - r.delta_dot) * kDeg);
    if (r.v > 0) s.speed_error_max_pct = std::max(s.speed_error_max_pct, 100 * std::abs(r.v_hat - r.v) / r.v);
    s.torque_max = std::max(s.torque_max, std::abs(r.u_applied));
    if (std::abs(r.t - settle_s) < std::abs(at_settle->t - settle_s)) at_settle = &r;
    if (settled && r.t >= settle_s) {
      s.max_phi_after_settle_deg = std::max(s.max_phi_after_settle_deg, std::abs(r.phi) * kDeg);
      bias_late.Add((r.gyro_bias_hat - r.gyro_bias) * kDeg);
      if (std::isfinite(e)) {
        late_sum += e;
        ++late_n;
      }
    }
    if (r.t >= late_s) s.max_phi_after_late_deg = std::max(s.max_phi_after_late_deg, std::abs(r.phi) * kDeg);
  }
  s.phi_at_settle_deg = settled ? at_settle->phi * kDeg : NAN;
  s.error_rms_deg = error.Rms();
  s.error_max_deg = error.max_abs;
  s.error_mean_late_deg = late_n ? late_sum / static_cast<double>(late_n) : NAN;
  s.rate_error_rms_deg_s = rate.Rms();
  s.steer_rate_error_rms_deg_s = steer_rate.Rms();
  s.bias_error_max_late_deg_s = bias_late.n ? bias_late.max_abs : NAN;
  return s;
}

nlohmann::json SensorRunStatsJson(const SensorRunStats& s) {
  // NaN is not JSON: null.
  auto n = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  return {{"t_end_s", n(s.t_end)},
          {"phi0_deg", n(s.phi0_deg)},
          {"settle_s", n(s.settle_s)},
          {"late_s", n(s.late_s)},
          {"phi_at_settle_deg", n(s.phi_at_settle_deg)},
          {"max_abs_phi_after_settle_deg", n(s.max_phi_after_settle_deg)},
          {"max_abs_phi_after_late_deg", n(s.max_phi_after_late_deg)},
          {"phi_final_deg", n(s.phi_final_deg)},
          {"roll_error_rms_deg", n(s.error_rms_deg)},
          {"roll_error_max_deg", n(s.error_max_deg)},
          {"roll_error_mean_after_settle_deg", n(s.error_mean_late_deg)},
          {"roll_rate_error_rms_deg_s", n(s.rate_error_rms_deg_s)},
          {"steer_rate_error_rms_deg_s", n(s.steer_rate_error_rms_deg_s)},
          {"speed_error_max_pct", n(s.speed_error_max_pct)},
          {"gyro_bias_start_deg_s", n(s.bias_start_deg_s)},
          {"gyro_bias_end_deg_s", n(s.bias_end_deg_s)},
          {"gyro_bias_error_end_deg_s", n(s.bias_error_end_deg_s)},
          {"gyro_bias_error_max_after_settle_deg_s", n(s.bias_error_max_late_deg_s)},
          {"torque_max_Nm", n(s.torque_max)}};
}

PrototypeChainRun SimulatePrototypeChain(const std::string& scenario, const gains::GainSchedule& schedule,
                                         double duration_s) {
  plant::Scenario sc = plant::LoadScenario(scenario);
  sc.duration = duration_s;
  plant::SimulatorConfig config;
  config.sensors.enabled = true;
  config.sensors.estimator.mode = plant::StateEstimatorConfig::Mode::kIntegrate;
  PrototypeChainRun r;
  r.record = SimulateScenario(sc, schedule, config);
  // The loop stops at a fall, so a fallen run has fewer periods than the scenario.
  const double n = static_cast<double>(r.record.rows.size());
  r.fallen = n + 0.5 < std::round(duration_s / config.dt);
  r.t_end = r.fallen ? n * config.dt : duration_s;
  return r;
}

std::string SensorPlotScript(const plant::Record& record, const std::string& path,
                             const SensorPlotOptions& o) {
  RequireEstimate(record, ("plot " + path).c_str());
  std::ostringstream g;
  g << process::GnuplotTerminal(path, o.width, o.height, "plot " + path);
  // At most ~6000 points per curve, as run_plot's: a long run's picture stays small.
  const std::size_t step = std::max<std::size_t>(1, record.rows.size() / 6000);
  // t, φ, φ̂, φ̂ − φ (deg), b, b̂ (°/s), δ̇, δ̇̂ (°/s), v, v̂ (m/s), T_δ applied (N·m).
  g << "$run << EOD\n";
  for (std::size_t i = 0; i < record.rows.size(); i += step) {
    const auto& r = record.rows[i];
    for (const double x : {r.t, r.phi * kDeg, r.phi_hat * kDeg, (r.phi_hat - r.phi) * kDeg,
                           r.gyro_bias * kDeg, r.gyro_bias_hat * kDeg, r.delta_dot * kDeg,
                           r.delta_dot_hat * kDeg, r.v, r.v_hat, r.u_applied}) {
      g << Cell(x) << ' ';
    }
    g << '\n';
  }
  g << "EOD\n";
  // The prototype's chain: t, φ, φ̂ (deg).
  g << "$proto << EOD\n";
  if (o.prototype != nullptr) {
    for (const auto& r : o.prototype->rows) g << Cell(r.t) << ' ' << Cell(r.phi * kDeg) << ' ' << Cell(r.phi_hat * kDeg) << '\n';
  }
  if (o.prototype == nullptr || o.prototype->rows.empty()) g << "NaN NaN NaN\n";
  g << "EOD\n";
  const double t0 = record.rows.front().t, t1 = std::max(record.rows.back().t, t0 + 1e-3);
  g << "set multiplot layout 3,2 title " << process::GnuplotQuote(o.title) << " font ',14'\n"
    << "set grid lc rgb '#dddddd'\nset border lc rgb '#555555'\n"
    << "set xrange [" << t0 << ":" << t1 << "]\nset xlabel 't (s)'\nset xzeroaxis lt -1 lc rgb '#999999'\n"
    << "set lmargin 11\nset rmargin 3\nset key top right opaque box\n";
  // The estimate drawn thin over the truth: where they part, the truth shows beneath. The
  // range is this run's: a prototype chain that falls leaves the panel.
  double roll_max = 0.5;
  for (const auto& r : record.rows) {
    for (const double x : {r.phi, r.phi_hat}) {
      if (std::isfinite(x)) roll_max = std::max(roll_max, 1.3 * std::abs(x) * kDeg);
    }
  }
  g << "set yrange [" << -roll_max << ":" << roll_max << "]\n";
  g << "set title 'roll angle: true {/Symbol f} and estimated (what the controller used)'\n"
    << "set ylabel '{/Symbol f} (deg)'\n"
    << "plot $run using 1:2 with lines lw 3 lc rgb '#1f77b4' title 'true', "
    << "$run using 1:3 with lines lw 1 lc rgb '#ff7f0e' title 'estimated'"
    << (o.prototype != nullptr
            ? ", $proto using 1:2 with lines lw 2 dt 2 lc rgb '#7f7f7f' title " +
                  process::GnuplotQuote("true, " + o.prototype_label) +
                  ", $proto using 1:3 with lines lw 1 dt 3 lc rgb '#7f7f7f' title 'its estimate'"
            : std::string())
    << "\n";
  g << "set yrange [*:*]\nunset key\nset title 'roll estimate error (estimated − true)'\nset ylabel 'error (deg)'\n"
    << "plot $run using 1:4 with lines lw 1 lc rgb '#d62728' notitle\n";
  g << "set key top right opaque box\nset title 'gyro bias: true (drifting) and estimated'\n"
    << "set ylabel 'bias (deg/s)'\n"
    << "plot $run using 1:5 with lines lw 3 lc rgb '#2ca02c' title 'true', "
    << "$run using 1:6 with lines lw 1 lc rgb '#9467bd' title 'estimated'\n";
  g << "set title 'steer rate: true and estimated (observer on the pot)'\nset ylabel 'rate (deg/s)'\n"
    << "plot $run using 1:8 with lines lw 1 lc rgb '#ff7f0e' title 'estimated', "
    << "$run using 1:7 with lines lw 2 lc rgb '#1f77b4' title 'true'\n";
  g << "set title 'speed: true and measured (wheel encoder)'\nset ylabel 'v (m/s)'\n"
    << "plot $run using 1:9 with lines lw 3 lc rgb '#9467bd' title 'true', "
    << "$run using 1:10 with lines lw 1 lc rgb '#17becf' title 'measured'\n";
  const double lim = o.torque_limit;
  g << "set title 'steering torque T_{/Symbol d} (limit ±" << Cell(lim) << " N·m)'\n"
    << "set ylabel 'T_{/Symbol d} (N·m)'\nset yrange [" << -1.25 * lim << ":" << 1.25 * lim << "]\n"
    << "plot $run using 1:11 with lines lw 1 lc rgb '#d62728' title 'applied', "
    << lim << " with lines dt 2 lw 1.5 lc rgb '#ff7f0e' title '±limit', "
    << -lim << " with lines dt 2 lw 1.5 lc rgb '#ff7f0e' notitle\n"
    << "set yrange [*:*]\nunset multiplot\n";
  return g.str();
}

void PlotSensorRun(const plant::Record& record, const std::string& path, const SensorPlotOptions& o) {
  process::RunGnuplot(SensorPlotScript(record, path, o), "plot " + path);
}

}  // namespace riderless::tools
