#pragma once

/// @file
/// The paper's control law: u = K(v)·x with K(v) from the active gain schedule, saturated
/// at the actuator limit, with lock-free swaps of the schedule between two periods. A
/// schedule designed for a delay (issue 26) adds Σ held_i(v)·u_{k−i} over the torques this law
/// gave the last updates (the commands still in flight).

#include <array>
#include <memory>
#include <string>

#include "riderless/controller/controller_interface.h"
#include "riderless/controller/realtime_box.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"

namespace riderless::controller {

/// A schedule ready for the loop: built, checked and precomputed by the loader.
struct ActiveSchedule {
  ActiveSchedule(const gains::GainSchedule& s, double actuator_limit)
      : schedule_id(s.schedule_id), evaluator(s), actuator_limit(actuator_limit), model(s.model) {}
  std::string schedule_id;
  gains::GainScheduleEvaluator evaluator;
  double actuator_limit;  ///< N·m
  model::LpvModel model;  ///< the design's model: what --predict propagates the state with
};

class GainScheduledController final : public ControllerInterface {
 public:
  /// `blend_periods`: over how many updates a new schedule's gain is blended in linearly
  /// from the old one's (frozen at the swap), so a swap never kicks the handlebar. 0: none.
  /// `period_s`: the control period, for --predict's propagation over whole periods.
  explicit GainScheduledController(int blend_periods = 10, double period_s = 0.01)
      : blend_periods_(blend_periods), period_s_(period_s) {}

  /// Loader side: the schedule the loop switches to at its next update.
  void Publish(std::unique_ptr<ActiveSchedule> next) { box_.Publish(std::move(next)); }
  /// Loader side: frees a schedule the loop let go of.
  void Reclaim() { box_.Reclaim(); }

  bool Update(const ControlInput& in, ControlOutput& out) noexcept override;

  /// The state `tau_s` after `x` was sampled at speed v, by `model` (issue 26's predictor):
  /// a command acts τ after its state, so until then the torques this law gave for the last
  /// ⌈τ/T⌉ states hold — each for its own stretch, the oldest first (the exact hold split,
  /// as the plant applies them). No schedule or τ ≤ 0: x itself. **Real-time safe.**
  model::Vector4 Predict(const model::LpvModel& model, const model::Vector4& x, double v,
                         double tau_s) const noexcept;

  static constexpr int kHistory = 32;  ///< torques remembered: τ up to 31 periods
  static_assert(kHistory >= static_cast<int>(gains::kMaxHeldInputs),
                "a schedule's held gains read the torques remembered");

 private:
  /// The torque given j updates ago (j = 1: the last); 0 before the first.
  double Sent(int j) const noexcept;

  RealtimeBox<ActiveSchedule> box_;
  int blend_periods_;
  int blend_left_ = 0;
  gains::RowVector4 k_from_ = gains::RowVector4::Zero();  // old gain, frozen at the swap
  gains::RowVector4 k_last_ = gains::RowVector4::Zero();  // the gain applied last update
  std::array<double, gains::kMaxHeldInputs> held_from_{};  // held gains, as k_from_
  std::array<double, gains::kMaxHeldInputs> held_last_{};  // and as k_last_
  double period_s_;
  std::array<double, kHistory> sent_{};  // the torques of the last updates, ring
  int n_sent_ = 0, next_sent_ = 0;
};

}  // namespace riderless::controller
