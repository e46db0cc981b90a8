#pragma once

/// @file
/// The numbers the paper reads off its time plots, read off a run's record the same way:
/// the value at a time, the peak and when, when the roll last left a band (settling).

#include <optional>

#include "riderless/plant/recorder.h"

namespace riderless::tools {

/// The row nearest to time `t` (the record must not be empty).
const plant::RecordRow& RowAt(const plant::Record& record, double t);

struct Peak {
  double value = 0.0;  ///< signed, at the largest magnitude
  double t = 0.0;
};
/// The largest |φ| (and its sign) and when; of |T_δ applied| with `torque`.
Peak PeakRoll(const plant::Record& record);
Peak PeakTorque(const plant::Record& record);

/// The first time |φ| ≥ `level` rad, if ever.
std::optional<double> FirstRollAbove(const plant::Record& record, double level);

/// The time from which |φ| stays below `level` rad to the end of the record (nullopt if the
/// last row is above it).
std::optional<double> SettledBelow(const plant::Record& record, double level);

}  // namespace riderless::tools
