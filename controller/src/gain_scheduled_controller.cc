#include "riderless/controller/gain_scheduled_controller.h"

#include <algorithm>
#include <cmath>

namespace riderless::controller {

bool GainScheduledController::Update(const ControlInput& in, ControlOutput& out) noexcept {
  out = ControlOutput{};
  // The old schedule's gain here and now, before Acquire() may let go of that schedule.
  ActiveSchedule* before = box_.current();
  gains::RowVector4 k_before = gains::RowVector4::Zero();
  if (before != nullptr) k_before = before->evaluator.Evaluate(in.speed).K;

  bool swapped = false;
  ActiveSchedule* active = box_.Acquire(&swapped);
  if (active == nullptr) return false;
  if (swapped && before != nullptr && blend_periods_ > 0) {
    // Blend from the gain in force: the old schedule's, or, if a blend was still under
    // way, the blended gain applied last period. Either is frozen from here on.
    k_from_ = blend_left_ > 0 ? k_last_ : k_before;
    blend_left_ = blend_periods_;
  }

  const gains::GainAt g = active->evaluator.Evaluate(in.speed);
  gains::RowVector4 k = g.K;
  if (blend_left_ > 0) {
    const double alpha =
        1.0 - static_cast<double>(blend_left_) / static_cast<double>(blend_periods_ + 1);
    k = (1.0 - alpha) * k_from_ + alpha * g.K;
    --blend_left_;
    out.blending = true;
  }
  k_last_ = k;
  const double u = k(0) * in.phi + k(1) * in.delta + k(2) * in.phi_dot + k(3) * in.delta_dot;
  const double limit = active->actuator_limit;
  out.torque_unsaturated = u;
  out.torque = std::clamp(u, -limit, limit);
  out.saturated = std::abs(u) > limit;
  out.speed_clamped = g.clamped;
  out.swapped = swapped;
  out.schedule_id = active->schedule_id;
  return true;
}

}  // namespace riderless::controller
