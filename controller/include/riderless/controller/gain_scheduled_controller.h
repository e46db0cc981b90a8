#pragma once

/// @file
/// The paper's control law: u = K(v)·x with K(v) from the active gain schedule, saturated
/// at the actuator limit, with lock-free swaps of the schedule between two periods.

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
      : schedule_id(s.schedule_id), evaluator(s), actuator_limit(actuator_limit) {}
  std::string schedule_id;
  gains::GainScheduleEvaluator evaluator;
  double actuator_limit;  ///< N·m
};

class GainScheduledController final : public ControllerInterface {
 public:
  /// `blend_periods`: over how many updates a new schedule's gain is blended in linearly
  /// from the old one's (frozen at the swap), so a swap never kicks the handlebar. 0: none.
  explicit GainScheduledController(int blend_periods = 10) : blend_periods_(blend_periods) {}

  /// Loader side: the schedule the loop switches to at its next update.
  void Publish(std::unique_ptr<ActiveSchedule> next) { box_.Publish(std::move(next)); }
  /// Loader side: frees a schedule the loop let go of.
  void Reclaim() { box_.Reclaim(); }

  bool Update(const ControlInput& in, ControlOutput& out) noexcept override;

 private:
  RealtimeBox<ActiveSchedule> box_;
  int blend_periods_;
  int blend_left_ = 0;
  gains::RowVector4 k_from_ = gains::RowVector4::Zero();  // old gain, frozen at the swap
  gains::RowVector4 k_last_ = gains::RowVector4::Zero();  // the gain applied last update
};

}  // namespace riderless::controller
