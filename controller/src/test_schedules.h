#pragma once

// Small, valid gain schedules for the controller's unit tests.

#include <string>

#include "riderless/gains/gain_schedule.h"
#include "riderless/model/lpv_model.h"

namespace riderless::controller::testing {

/// Two grid points, Y = I so K̄ = K, the same gain at both ends.
inline gains::GainSchedule ConstantSchedule(const std::string& id, const gains::RowVector4& k,
                                            double limit = 1.5) {
  gains::GainSchedule s;
  s.schedule_id = id;
  s.label = id;
  s.model = model::PaperPrototype();
  s.design.actuator_limit = limit;
  s.speeds = {0.0, 5.0};
  s.K = {k, k};
  s.Y = {gains::Matrix4::Identity(), gains::Matrix4::Identity()};
  s.Kbar = {k, k};
  s.interpolation = gains::Interpolation::kPaper;
  s.certified_range = {0.5, 4.5};
  return s;
}

}  // namespace riderless::controller::testing
