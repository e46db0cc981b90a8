#pragma once

// Private to the gains tests: small hand-made schedules (no solver involved).

#include <Eigen/Cholesky>

#include "riderless/gains/gain_schedule.h"

namespace riderless::gains::testing {

/// Three speeds 1, 2, 3 m/s with made-up SPD Y and K̄ on the paper's model; K = K̄·Y⁻¹.
inline GainSchedule SmallSchedule() {
  GainSchedule s;
  s.label = "test";
  s.model = model::PaperPrototype();
  s.speeds = {1.0, 2.0, 3.0};
  for (int j = 0; j < 3; ++j) {
    Matrix4 l;
    l << 1, 0, 0, 0,  //
        0.1 * j, 2, 0, 0,  //
        -0.3, 0.2, 3 + j, 0,  //
        0.4, -0.1 * j, 0.5, 4;
    const Matrix4 y = l * l.transpose();
    const RowVector4 kbar(-20.0 - j, 3.0, -5.0 + j, 1.5);
    s.Y.push_back(y);
    s.Kbar.push_back(kbar);
    s.K.push_back(y.llt().solve(kbar.transpose()).transpose());
  }
  s.design.solver = "sdpa";
  s.design.status = "optimal";
  s.design.objective = "test";
  s.certified_range = {1.0, 3.0};
  s.schedule_id = ComputeScheduleId(s);
  return s;
}

}  // namespace riderless::gains::testing
