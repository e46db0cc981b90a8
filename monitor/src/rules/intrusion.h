#pragma once

#include <cstdint>
#include <string>

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Command ownership, as the plant reports it in its status (docs/failover.md):
///   - intrusion: ERROR while the plant's count of foreign commands (from writers reported as
///     disagreeing with the controller in charge; never applied) rises, naming the last such writer;
///     OK again once it has not risen for clear_hold. Subject: the writer's GUID.
///   - which controller is in charge: an event of this rule's level (subject "controller")
///     each time the plant's writer in charge changes, saying who took over from whom.
/// A new plant process (a status of a new source_id) starts its counts afresh.
class IntrusionRule final : public BicycleRule {
 public:
  IntrusionRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kIntrusion, config, facts, out) {}

  void OnStatus(const bus::PlantStatus& s, std::int64_t now_ns) override;
  void Tick(std::int64_t now_ns) override;
  const Channel* Find(std::string_view /*subject*/) const override { return &intrusion_; }
  Level Worst() const override { return intrusion_.level(); }

 private:
  Channel intrusion_;
  std::uint64_t foreign_ = 0;
  std::uint32_t plant_ = 0;  // the source of the last status
  std::int64_t last_rise_ns_ = INT64_MIN / 2;
  std::string writer_;
  std::string commander_;
  std::uint32_t commander_source_ = 0;
};

}  // namespace riderless::monitor
