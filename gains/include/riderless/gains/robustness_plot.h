#pragma once

/// @file
/// What the closed loop tolerates over speed (robustness.h), drawn for one or more schedules
/// side by side: the speed reading it survives (r_max: K(r·v) on the bicycle at v), the disk
/// margin at the plant input, and the initial roll it recovers from under the actuator limit
/// (the invariant-ellipsoid bound and the simulation), each against what the paper's run needs.

#include <string>
#include <utility>
#include <vector>

#include "riderless/gains/robustness.h"

namespace riderless::gains {

/// A schedule's name (the legend) and its figures.
using NamedRobustness = std::pair<std::string, RobustnessReport>;

/// The gnuplot script that draws `schedules` to `path` (.png or .svg; std::invalid_argument
/// otherwise).
std::string RobustnessPlotScript(const std::vector<NamedRobustness>& schedules,
                                 const std::string& path);

/// Draws it (RobustnessPlotScript, then gnuplot). Throws as process::RunGnuplot does.
void PlotRobustness(const std::vector<NamedRobustness>& schedules, const std::string& path);

}  // namespace riderless::gains
