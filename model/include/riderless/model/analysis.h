#pragma once

/// @file
/// Open-loop analysis of an LpvModel at frozen speed: eigenvalues, the self-stable speed
/// range (weave and capsize speeds) and how well the steering torque controls each mode.
/// None of this is for the real-time path (it allocates and iterates).

#include <array>
#include <complex>
#include <optional>
#include <vector>

#include "riderless/model/lpv_model.h"

namespace riderless::model {

/// The four eigenvalues of A(v), sorted by descending real part, then descending imaginary
/// part (so a complex pair appears as λ, λ̄).
std::array<std::complex<double>, 4> Eigenvalues(const LpvModel& model, double v);

/// max Re λ(A(v)): the bicycle is (asymptotically) self-stable at v iff this is < 0.
double MaxRealPart(const LpvModel& model, double v);

/// Where to look for a change of stability, and how precisely to locate it.
struct SpeedSearch {
  double v_min = 0.0;        ///< m/s
  double v_max = 20.0;       ///< m/s
  double grid_step = 0.01;   ///< scan step before bisection, m/s; crossings closer than
                             ///< this to each other can be missed
  double tolerance = 1e-13;  ///< bisection stops when the bracket is this narrow, m/s
};

/// The weave speed: the lowest speed in [v_min, v_max] at which the oscillatory (complex
/// pair) mode with the largest real part turns from unstable (Re > 0) to stable, located
/// by a scan of `grid_step` and bisection. nullopt if it does not happen in the range.
/// Throws std::invalid_argument if the search range or steps are not positive and finite.
std::optional<double> WeaveSpeed(const LpvModel& model, const SpeedSearch& search = {});

/// The capsize speed: the lowest speed above the weave speed (or above v_min if there is
/// no weave speed) at which the largest real (non-oscillatory) eigenvalue turns from stable
/// to unstable. nullopt if it does not happen in the range.
std::optional<double> CapsizeSpeed(const LpvModel& model, const SpeedSearch& search = {});

/// How well the steering input B reaches one eigenvalue of A(v).
struct ModeControllability {
  std::complex<double> eigenvalue;
  /// Scaled Popov–Belevitch–Hautus measure σ_min([(λI − A)/‖A‖₂, B/‖B‖₂]) ∈ [0, ~1]:
  /// 0 iff the mode is uncontrollable from the steering torque. Invariant to the units of
  /// the input; robust at defective (merging) eigenvalues.
  double pbh;
  /// |wᴴB| / (‖w‖·‖B‖) with w the left eigenvector: the cosine of the angle between the
  /// input and the mode's left eigenvector, ∈ [0, 1]. NaN where A(v) is defective (two
  /// eigenvalues merge, e.g. where the weave pair forms), since w is not defined there.
  double modal;
};

/// Controllability of (A(v), B) at one speed.
struct ControllabilityReport {
  double v;
  /// 1/cond of the controllability matrix [B, AB, A²B, A³B] with each column scaled to
  /// unit length (σ_min/σ_max ∈ [0, 1]; 0 iff uncontrollable). A global measure; small
  /// values mean some direction of the state needs a large input.
  double scaled_krylov;
  /// One entry per eigenvalue, in the order of Eigenvalues().
  std::array<ModeControllability, 4> modes;
  /// min pbh over the unstable modes (Re λ ≥ 0); +inf if none is unstable. Small where the
  /// steering loses its grip on an unstable mode.
  double worst_unstable_pbh;
};

ControllabilityReport Controllability(const LpvModel& model, double v);

/// Controllability over a speed grid start, start+step, ..., ≤ stop (inclusive to within
/// 1e-9·step). Throws std::invalid_argument for a non-finite or empty range or step ≤ 0.
std::vector<ControllabilityReport> ControllabilityOverSpeeds(const LpvModel& model,
                                                             double start, double stop,
                                                             double step);

}  // namespace riderless::model
