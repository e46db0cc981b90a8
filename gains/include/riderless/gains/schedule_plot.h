#pragma once

/// @file
/// A gain schedule drawn as the paper draws its design (Figs. 5, 12 and 16): the gains K(v)
/// over speed, the closed-loop poles of A(v) + B·K(v) over the certified range against the
/// design region (the sector of damping ζ and the disk of radius r, eqs. 9–10), and the
/// worst damping and largest |λ| at each speed against ζ and r. From the closed-loop check
/// (schedule_check.h), on its fine grid, so the picture shows what the controller runs.
/// When the check carries the delay margin (CheckOptions::delay_margin), a fifth panel draws
/// it and the lost commands the loop recovers from against speed, with runs' measured command
/// latency on the same axes (issue 26, item 3).

#include <string>
#include <vector>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"

namespace riderless::gains {

/// A run's measured command latency (round trip, state to command), drawn over the speeds
/// the run went through in the delay-margin panel.
struct MeasuredLatency {
  std::string label;
  double v_min = 0.0, v_max = 0.0;  ///< m/s
  double latency_ms = 0.0;          ///< e.g. the run's p99
};

/// The gnuplot script that draws `schedule` with its check `report` to `path` (.png or .svg;
/// std::invalid_argument otherwise), and `measured` in the margin panel (none: not drawn).
std::string SchedulePlotScript(const GainSchedule& schedule, const CheckReport& report,
                               const std::string& path,
                               const std::vector<MeasuredLatency>& measured = {});

/// Draws it (SchedulePlotScript, then gnuplot). Throws as process::RunGnuplot does.
void PlotSchedule(const GainSchedule& schedule, const CheckReport& report, const std::string& path,
                  const std::vector<MeasuredLatency>& measured = {});

}  // namespace riderless::gains
