#pragma once

/// @file
/// `riderless-plant --eigenvalues`: the open-loop eigenvalues of a model over a speed range,
/// as JSON and as a picture like the paper's Figs. 3 and 4.

#include <string>

#include <nlohmann/json.hpp>

#include "riderless/model/lpv_model.h"

namespace riderless::plant {

/// start:stop:step in m/s, e.g. "0:10:0.5"; stop is included (to within 1e-9·step).
struct SpeedRange {
  double start = 0.0, stop = 10.0, step = 0.5;
  /// The speeds start, start+step, ..., ≤ stop.
  std::size_t count() const;
  double at(std::size_t i) const { return start + static_cast<double>(i) * step; }
};

/// Parses "start:stop:step". Throws std::invalid_argument quoting the text and saying what
/// was expected: three numbers, finite, start ≥ 0, stop ≥ start, step > 0, at most 100000
/// speeds.
SpeedRange ParseSpeedRange(const std::string& text);

/// {"model": name, "source": ..., "weave_speed": v or null, "capsize_speed": v or null,
///  "speeds": [{"v": 0.0, "eigenvalues": [[re, im], ...]}, ...]}
/// Eigenvalues sorted by descending real part. Weave/capsize searched over [0, 20] m/s.
nlohmann::json EigenvalueReport(const model::LpvModel& model, const SpeedRange& speeds);

/// Draws the report as a PNG with gnuplot: left, the eigenvalues in the complex plane
/// (Fig. 3, v = start marked); right, their real parts (solid) and imaginary parts (dotted)
/// against speed (Fig. 4) with the weave and capsize speeds marked. Throws
/// std::runtime_error if gnuplot is not on PATH (naming the Debian package gnuplot-nox) or
/// fails (with its exit status and stderr).
void PlotEigenvalues(const nlohmann::json& report, const std::string& png_path);

}  // namespace riderless::plant
