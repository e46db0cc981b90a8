#include "riderless/controller/gain_scheduled_controller.h"

#include <algorithm>
#include <cmath>

#include "riderless/model/discretize.h"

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
    held_from_ = held_last_;  // the held gains in force (last update's: the speed barely moved)
  }

  const gains::GainAt g = active->evaluator.Evaluate(in.speed);
  gains::RowVector4 k = g.K;
  // A design for a delay feeds back the commands in flight (held_input_design.h); a plain one
  // has none, so a swap either way blends them in or out like K.
  std::array<double, gains::kMaxHeldInputs> held{};
  active->evaluator.EvaluateHeld(in.speed, &held);
  if (blend_left_ > 0) {
    const double alpha =
        1.0 - static_cast<double>(blend_left_) / static_cast<double>(blend_periods_ + 1);
    k = (1.0 - alpha) * k_from_ + alpha * g.K;
    for (std::size_t i = 0; i < held.size(); ++i) held[i] = (1.0 - alpha) * held_from_[i] + alpha * held[i];
    --blend_left_;
    out.blending = true;
  }
  k_last_ = k;
  held_last_ = held;
  model::Vector4 x(in.phi, in.delta, in.phi_dot, in.delta_dot);
  // A design for a delay already acts on the commands in flight: no prediction on top.
  if (in.predict_s > 0 && active->evaluator.held_count() == 0) {
    x = Predict(active->model, x, in.speed, in.predict_s);
  }
  double u = k(0) * x(0) + k(1) * x(1) + k(2) * x(2) + k(3) * x(3);
  // A plain schedule, not blending from a held one: u = K x exactly, as before issue 26.
  if (active->evaluator.held_count() > 0 || out.blending) {
    for (int i = 1; i <= static_cast<int>(held.size()) && i <= n_sent_; ++i) {
      u += held[static_cast<std::size_t>(i - 1)] * Sent(i);
    }
  }
  const double limit = active->actuator_limit;
  out.torque_unsaturated = u;
  out.torque = std::clamp(u, -limit, limit);
  sent_[next_sent_] = out.torque;
  next_sent_ = (next_sent_ + 1) % kHistory;
  n_sent_ = std::min(n_sent_ + 1, kHistory);
  out.saturated = std::abs(u) > limit;
  out.speed_clamped = g.clamped;
  out.swapped = swapped;
  out.schedule_id = active->schedule_id;
  return true;
}

double GainScheduledController::Sent(int j) const noexcept {
  return j <= n_sent_ ? sent_[static_cast<std::size_t>((next_sent_ - j + kHistory) % kHistory)] : 0.0;
}

model::Vector4 GainScheduledController::Predict(const model::LpvModel& model,
                                               const model::Vector4& x, double v,
                                               double tau_s) const noexcept {
  if (!(tau_s > 0) || !(period_s_ > 0) || !std::isfinite(v)) return x;
  // A horizon is the plant's word (outside data): past the history it is cut there, before
  // the conversion, which would be undefined for a huge one.
  const int whole = static_cast<int>(std::min(tau_s / period_s_, static_cast<double>(kHistory - 1)));
  const double part = std::min(tau_s - whole * period_s_, period_s_);
  const auto given = [&](int j) { return Sent(j); };
  model::Vector4 y = x;
  model::DiscreteModel d;
  // From the sampling until τ: the answer to the state `whole + 1` back holds for the
  // fraction, then each later answer for a whole period, up to the last one.
  if (part > 1e-9) {
    model::DiscretizeZoh(model, v, part, &d);
    y = d.Ad * y + d.Bd * given(whole + 1);
  }
  if (whole > 0) {
    model::DiscretizeZoh(model, v, period_s_, &d);
    for (int j = whole; j >= 1; --j) y = d.Ad * y + d.Bd * given(j);
  }
  return y;
}

}  // namespace riderless::controller
