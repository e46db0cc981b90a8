#pragma once

// Test helper: a stabilising gain for the tests' closed loops, by pole placement (Ackermann)
// on the speed-frozen model. Not a design tool (that is gains/): it ignores v̇ and saturation.

#include <array>
#include <complex>

#include "riderless/model/lpv_model.h"

namespace riderless::plant::testing {

/// K with eig(A(v) + B·K) = poles (u = K·x, the paper's sign convention). Poles must come in
/// conjugate pairs.
std::array<double, 4> PlacePoles(const model::LpvModel& m, double v,
                                 const std::array<std::complex<double>, 4>& poles);

/// The tests' "reasonable controller" for the paper's bicycle at walking pace, one fixed gain
/// (no scheduling): poles placed at v = 1.0 m/s (the slowest speed of the paper's runs) at
/// −2 ± 1i (ζ = 0.89), −3 and −4 rad/s, inside the paper's ζ ≥ 0.6, ω_n ≤ 20 rad/s region.
/// K ≈ [30.83, −2.201, 7.938, −0.772]; the closed loop is stable from ≈ 0.9 to beyond 3 m/s
/// (placed at 1.5 m/s instead, it goes unstable below 1.3 m/s and the 1.7 → 1.0 m/s run
/// diverges after 6 s: why the paper schedules its gains). kφ ≈ 31 N·m/rad is within the
/// paper's |kφ| of 25–35 (Fig. 16; the paper plots it negative: a sign convention).
std::array<double, 4> WalkingPaceGain();

}  // namespace riderless::plant::testing
