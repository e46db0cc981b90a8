#include "riderless/plant/run_summary.h"

#include <algorithm>
#include <cmath>

namespace riderless::plant {

LatencyHistogram::LatencyHistogram(std::uint32_t max_us) : bins_(max_us + 1, 0) {}

void LatencyHistogram::Add(double us) noexcept {
  if (!(us >= 0)) us = 0;  // NaN or negative (clock step): count as 0
  ++count_;
  max_ = std::max(max_, us);
  const double bin = std::floor(us);
  if (bin >= static_cast<double>(bins_.size())) {
    ++overflow_;
  } else {
    ++bins_[static_cast<std::size_t>(bin)];
  }
}

double LatencyHistogram::Quantile(double q) const {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // The smallest value with at least ceil(q·n) samples at or below it.
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) return static_cast<double>(i);
  }
  return max_;
}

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
       {{"p50", latency_.Quantile(0.5)}, {"p99", latency_.Quantile(0.99)}, {"max", latency_.max()}}},
  };
}

}  // namespace riderless::plant
