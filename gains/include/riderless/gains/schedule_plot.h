#pragma once

/// @file
/// A gain schedule drawn as the paper draws its design (Figs. 5, 12 and 16): the gains K(v)
/// over speed, the closed-loop poles of A(v) + B·K(v) over the certified range against the
/// design region (the sector of damping ζ and the disk of radius r, eqs. 9–10), and the
/// worst damping and largest |λ| at each speed against ζ and r. From the closed-loop check
/// (schedule_check.h), on its fine grid, so the picture shows what the controller runs.
/// When the check carries the delay margin (CheckOptions::delay_margin), a fifth panel draws
/// it and the lost commands the loop recovers from against speed.

#include <string>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/schedule_check.h"

namespace riderless::gains {

/// The gnuplot script that draws `schedule` with its check `report` to `path` (.png or .svg;
/// std::invalid_argument otherwise).
std::string SchedulePlotScript(const GainSchedule& schedule, const CheckReport& report,
                               const std::string& path);

/// Draws it (SchedulePlotScript, then gnuplot). Throws as process::RunGnuplot does.
void PlotSchedule(const GainSchedule& schedule, const CheckReport& report, const std::string& path);

}  // namespace riderless::gains
