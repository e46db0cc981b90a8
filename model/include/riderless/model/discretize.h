#pragma once

/// @file
/// Exact zero-order-hold discretization of the speed-frozen LPV model:
///   x[k+1] = Ad x[k] + Bd u[k] + Ed T_φ[k]
/// with u and T_φ held constant over the period dt and v frozen. Computed as
///   exp([[A, B, E], [0, 0, 0]]·dt) = [[Ad, Bd, Ed], [0, 1, 0], [0, 0, 1]]
/// (Van Loan), with Eigen's Padé scaling-and-squaring matrix exponential on fixed-size 6×6
/// matrices. **Allocation-free**: safe on the plant's periodic path.

#include "riderless/model/lpv_model.h"

namespace riderless::model {

/// One period's transition matrices.
struct DiscreteModel {
  Matrix4 Ad;
  Vector4 Bd;
  Vector4 Ed;
};

/// Writes the ZOH discretization of `model` at speed v (m/s) over dt (s) into `*out`.
/// **Real-time safe**: no allocation, no exceptions. Preconditions (asserted, not checked
/// in release builds): v and dt finite, dt > 0, out non-null.
void DiscretizeZoh(const LpvModel& model, double v, double dt, DiscreteModel* out);

/// Convenience overload returning the result. Throws std::invalid_argument if v or dt is not
/// finite or dt ≤ 0.
DiscreteModel DiscretizeZoh(const LpvModel& model, double v, double dt);

}  // namespace riderless::model
