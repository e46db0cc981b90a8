#pragma once

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Actuator saturation: the fraction of the last window's commands at the actuator limit
/// (WARN on any, or on a fraction; ERROR on a larger one). Subject "controller".
class SaturationRule final : public BicycleRule {
 public:
  SaturationRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kSaturation, config, facts, out),
        window_(config.saturation.window_ns, config.period_ns) {}

  void OnCommand(const bus::Command& c, std::int64_t now_ns) override;
  void Tick(std::int64_t now_ns) override;
  const Channel* Find(std::string_view /*subject*/) const override { return &saturation_; }
  Level Worst() const override { return saturation_.level(); }

 private:
  void Propose(std::int64_t now_ns);

  Channel saturation_;
  SlidingWindow window_;
  double last_saturated_torque_ = 0;
  bool answered_any_ = false;
  std::uint64_t last_answered_ = 0;  ///< the state the last command answered
};

}  // namespace riderless::monitor
