#pragma once

/// @file
/// A run drawn the way the paper draws its experiments (Figs. 8–13): roll φ(t), steer δ(t),
/// the steering torque T_δ(t) against the ±limit of the actuator, the speed v(t), the roll
/// disturbance T_φ(t) and the command latency, one panel each on a shared time axis, from
/// the plant's per-period record (`--record`, plant/README.md).

#include <string>
#include <vector>

#include "riderless/plant/recorder.h"

namespace riderless::tools {

/// A value the paper states on one of its time plots ("about 20° after 3.5 s"), drawn on
/// ours as a ring with its words, so the two can be compared at a glance.
struct PaperPoint {
  enum Panel { kRoll, kSpeed, kTorque } panel = kRoll;
  double t = 0.0;  ///< s
  double y = 0.0;  ///< in the panel's unit: degrees, m/s or N·m
  std::string label;
};

struct RunPlotOptions {
  std::string title;          ///< e.g. "paper-controlled, plant fastdds / controller cyclonedds"
  double torque_limit = 1.5;  ///< N·m, drawn as ±limit lines
  double period_ms = 10.0;    ///< drawn on the latency panel: a command later than this is late
  std::vector<PaperPoint> paper;  ///< the paper's stated values, if any
  /// A second run of the same experiment drawn over the first (roll, steer, torque, speed;
  /// e.g. the same scenario under another gain schedule), with the names of both in the keys.
  const plant::Record* second = nullptr;
  std::string first_label, second_label;
  int width = 1400, height = 1000;
};

/// The gnuplot script that draws `record` to `path` (.png or .svg), data inline. Throws
/// std::invalid_argument for another extension or an empty record.
std::string RunPlotScript(const plant::Record& record, const std::string& path,
                          const RunPlotOptions& options);

/// A CLI11 check for a picture's name: "" when it ends in .png or .svg, else what is wrong.
std::string PictureFile(const std::string& path);

/// Draws `record` to `path` (RunPlotScript, then gnuplot). Throws as RunGnuplot does.
void PlotRun(const plant::Record& record, const std::string& path, const RunPlotOptions& options);

}  // namespace riderless::tools
