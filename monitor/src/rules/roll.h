#pragma once

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Roll bounds: WARN and ERROR on |φ| with hysteresis in value, ERROR latched once the
/// bicycle has fallen (until a new plant), ERROR on a φ that is not finite. Subject "plant".
/// A state with link_lost (a hardware gateway without its board) is not judged: no roll was
/// measured, and the link rule reports it.
class RollRule final : public BicycleRule {
 public:
  RollRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kRoll, config, facts, out) {}

  void OnState(const bus::State& s, Arrival arrival, std::int64_t now_ns) override;
  const Channel* Find(std::string_view /*subject*/) const override { return &roll_; }
  Level Worst() const override { return roll_.level(); }

 private:
  Channel roll_;
};

}  // namespace riderless::monitor
