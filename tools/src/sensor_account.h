#pragma once

/// @file
/// The controlled run on a real bicycle's sensors (issue 29), measured and drawn for
/// `riderless report`: the plant's record with the estimate's columns (riderless-plant
/// --sensors --record-estimate) holds, each period, the true state beside the state the
/// controller was given. The paper's prototype could only draw its estimate (an integrated
/// rate gyro); the simulator draws both, so what the estimator's error does to the true roll
/// is seen, not assumed.

#include <string>

#include <nlohmann/json.hpp>

#include "riderless/gains/gain_schedule.h"
#include "riderless/plant/recorder.h"

namespace riderless::tools {

/// What the report quotes of that run, every number read off its record.
struct SensorRunStats {
  double t_end = 0.0;               ///< s, the last period's start
  double phi0_deg = 0.0;            ///< true roll at the release
  double settle_s = 0.0, late_s = 0.0;  ///< the windows below start here, s
  double phi_at_settle_deg = 0.0;   ///< true roll at settle_s (the paper: "about 0.1° after 10 s")
  double max_phi_after_settle_deg = 0.0;  ///< max |φ| for t ≥ settle_s
  double max_phi_after_late_deg = 0.0;    ///< max |φ| for t ≥ late_s (NaN if the run is shorter)
  double phi_final_deg = 0.0;
  /// φ̂ − φ over the whole run: rms, largest magnitude, and its mean over t ≥ settle_s (a slow
  /// error the loop turns into a steady lean: docs/sensors.md).
  double error_rms_deg = 0.0, error_max_deg = 0.0, error_mean_late_deg = 0.0;
  double rate_error_rms_deg_s = 0.0;        ///< φ̇̂ − φ̇, rms
  double steer_rate_error_rms_deg_s = 0.0;  ///< δ̇̂ − δ̇, rms
  double speed_error_max_pct = 0.0;         ///< max |v̂ − v| / v, percent
  double bias_start_deg_s = 0.0, bias_end_deg_s = 0.0;  ///< the gyro's true bias, °/s
  double bias_error_end_deg_s = 0.0;  ///< b̂ − b in the last period, °/s
  double bias_error_max_late_deg_s = 0.0;  ///< max |b̂ − b| for t ≥ settle_s, °/s
  double torque_max = 0.0;  ///< max |T_δ applied|, N·m
};

/// Reads the stats off `record`. Throws std::invalid_argument if it has no estimate columns
/// (recorded without --record-estimate) or no rows, naming what is missing.
SensorRunStats MeasureSensorRun(const plant::Record& record, double settle_s = 10.0,
                                double late_s = 60.0);

/// The stats as JSON (report.json's "sensor_run"), in the units their names say.
nlohmann::json SensorRunStatsJson(const SensorRunStats& s);

/// The same scenario on the same simulated sensors (seed 1, as riderless-plant's default)
/// with the paper's prototype chain instead of the estimator (StateEstimatorConfig::Mode::
/// kIntegrate: the gyro integrated from the pendulum's roll, its bias never removed), in-process
/// under `schedule` for `duration_s`: what the drift does when nothing estimates it.
struct PrototypeChainRun {
  plant::Record record;  ///< with the estimate's columns; ends early if it fell
  bool fallen = false;
  double t_end = 0.0;  ///< s: when it fell (the end of its last period), else the duration
};
PrototypeChainRun SimulatePrototypeChain(const std::string& scenario, const gains::GainSchedule& schedule,
                                         double duration_s);

struct SensorPlotOptions {
  std::string title;
  double torque_limit = 1.5;  ///< N·m, drawn as ±limit lines
  /// If set, the prototype chain's true and estimated roll drawn on the roll panel too.
  const plant::Record* prototype = nullptr;
  std::string prototype_label = "the prototype chain";  ///< its key ("…, fell at 30.3 s")
  int width = 1400, height = 1000;
};

/// The gnuplot script drawing `record` to `path` (.png or .svg), six panels on a shared time
/// axis: true and estimated roll; the roll estimate's error; the gyro's bias, true and
/// estimated; true and estimated steer rate; true and measured speed; the steering torque
/// against the limit. Throws as MeasureSensorRun for a record without the estimate, and
/// std::invalid_argument for another extension.
std::string SensorPlotScript(const plant::Record& record, const std::string& path,
                             const SensorPlotOptions& options);

/// Draws it (SensorPlotScript, then gnuplot). Throws as RunGnuplot does.
void PlotSensorRun(const plant::Record& record, const std::string& path, const SensorPlotOptions& options);

}  // namespace riderless::tools
