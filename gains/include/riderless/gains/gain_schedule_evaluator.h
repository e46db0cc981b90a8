#pragma once

/// @file
/// K(v) from a gain schedule, for the real-time path.

#include <array>
#include <vector>

#include "riderless/gains/gain_schedule.h"

namespace riderless::gains {

/// The gain at one speed.
struct GainAt {
  RowVector4 K;         ///< u = K·x
  double v_used;        ///< the speed K was evaluated at (v clamped to the certified range)
  bool clamped;         ///< v was outside the certified range (or not finite) and was clamped
};

/// Evaluates K(v) exactly as the schedule's "interpolation" says, for any v.
///
/// Construction (off the real-time path) copies the grid and precomputes, per segment, the
/// interpolation data. **Evaluate() is real-time safe**: no heap allocation, no locks, no
/// exceptions, bounded time (an O(1) segment lookup on a uniform grid, else a binary search
/// over at most log₂(#speeds) steps, then a fixed-size 4x4 Cholesky solve). A speed outside
/// the certified range — or NaN — is clamped to the range's nearer edge (NaN: the lower
/// edge) and flagged, never extrapolated.
class GainScheduleEvaluator {
 public:
  /// Throws std::invalid_argument if the schedule is inconsistent (as the parser would).
  explicit GainScheduleEvaluator(const GainSchedule& schedule);

  /// K(v), clamped to the certified range. Real-time safe (see class doc).
  GainAt Evaluate(double v) const noexcept;

  /// K(v) with v clamped to the grid [speeds.front(), speeds.back()] instead of the
  /// certified range: for the check, which also has to look outside the certified range.
  GainAt EvaluateOnGrid(double v) const noexcept;

  /// The held gains at v (gain_schedule.h, "held_gains"), linear between the grid points, v
  /// clamped to the certified range as Evaluate clamps it: written to held[0..count), the
  /// count returned (0 for a plain schedule). Real-time safe.
  int EvaluateHeld(double v, std::array<double, kMaxHeldInputs>* held) const noexcept;
  /// The same with v clamped to the grid, as EvaluateOnGrid (for the check).
  int EvaluateHeldOnGrid(double v, std::array<double, kMaxHeldInputs>* held) const noexcept;
  /// The number of held gains (0: a plain schedule).
  int held_count() const { return held_count_; }
  /// Y(v) and K̄(v) as interpolated (for "linear-K", K̄(v) = K(v)·Y(v)), v clamped to the grid.
  void Interpolants(double v, Matrix4* y, RowVector4* kbar) const noexcept;

  /// The slope dY/dv on the segment holding v (clamped to the grid). At a grid point it is
  /// the slope of the segment to its right (of the last segment at the top end).
  Matrix4 YSlope(double v) const noexcept;

  double certified_lo() const { return lo_; }
  double certified_hi() const { return hi_; }
  const std::vector<double>& speeds() const { return speeds_; }
  Interpolation interpolation() const { return interpolation_; }

 private:
  int Segment(double v) const noexcept;  // v within the grid; returns j with v ∈ [v_j, v_j+1]
  GainAt EvaluateClamped(double v, double lo, double hi) const noexcept;
  int EvaluateHeldClamped(double v, double lo, double hi,
                          std::array<double, kMaxHeldInputs>* held) const noexcept;

  Interpolation interpolation_;
  std::vector<double> speeds_;
  std::vector<Matrix4> y_;
  std::vector<RowVector4> kbar_;
  std::vector<RowVector4> k_;
  std::vector<std::array<double, kMaxHeldInputs>> held_;  // per speed; empty: plain
  int held_count_ = 0;
  double lo_, hi_;
  bool uniform_;
  double inv_h_;  // 1/h of a uniform grid
};

}  // namespace riderless::gains
