#include "riderless/plant/run_summary.h"

#include <algorithm>
#include <cmath>

namespace riderless::plant {


void RunSummary::AddPeriod(double phi, double u_cmd, double u_applied, bool saturated) noexcept {
  ++periods_;
  phi_max_abs_ = std::max(phi_max_abs_, std::abs(phi));
  u_max_abs_ = std::max(u_max_abs_, std::abs(u_applied));
  if (std::isfinite(u_cmd)) u_cmd_max_abs_ = std::max(u_cmd_max_abs_, std::abs(u_cmd));
  if (saturated) ++saturated_periods_;
}

void RunSummary::Finish(double t_end, double phi_final, bool fallen) noexcept {
  t_end_ = t_end;
  phi_final_ = phi_final;
  fallen_ = fallen;
  phi_max_abs_ = std::max(phi_max_abs_, std::abs(phi_final));
}

nlohmann::json RunSummary::ToJson() const {
  return {
      {"fallen", fallen_},
      {"t_end", t_end_},
      {"phi_final_rad", phi_final_},
      {"phi_max_abs_rad", phi_max_abs_},
      {"u_max_abs_Nm", u_max_abs_},
      {"u_cmd_max_abs_Nm", u_cmd_max_abs_},
      {"saturated_s", saturated_s()},
      {"late_commands", late_},
      {"missing_commands", missing_},
      {"rejected_commands", rejected_},
      {"periods", periods_},
      {"dropped_rows", dropped_rows_},
      {"latency_us",
       {{"p50", latency_.PercentileUs(0.5)}, {"p99", latency_.PercentileUs(0.99)}, {"max", latency_.MaxUs()}}},
  };
}

}  // namespace riderless::plant
