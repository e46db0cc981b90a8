#pragma once

#include <string>

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Gain schedules: the active schedule (an OK event when it changes), a rejected schedule
/// (WARN for rejected_hold, subject the schedule's id), and the speed outside the active
/// schedule's certified range (WARN, subject "speed-range").
class GainsRule final : public BicycleRule {
 public:
  GainsRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kGains, config, facts, out) {}

  void OnCommand(const bus::Command& c, std::int64_t now_ns) override;
  void OnAck(const bus::GainScheduleAck& a, std::int64_t now_ns) override;
  void Tick(std::int64_t now_ns) override;
  /// "speed-range", or any schedule id (the rejection level).
  const Channel* Find(std::string_view subject) const override {
    return subject == "speed-range" ? &speed_ : &reject_;
  }
  Level Worst() const override { return Max(speed_.level(), reject_.level()); }

 private:
  Channel speed_;
  std::int64_t clamped_last_ns_ = INT64_MIN / 2;
  Channel reject_;
  std::int64_t reject_until_ns_ = INT64_MIN / 2;
  std::string active_;
  bool active_known_ = false;
};

}  // namespace riderless::monitor
