#pragma once

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// The plant's serial link to a bicycle's board (riderless-plant --hardware): ERROR while the
/// State says the link is lost (no measurement, the controller fails safe), WARN for a second
/// after the link refused or lost a frame (State.link_errors grew), OK otherwise; cleared
/// after the monitor's hold time. Subject "plant". A simulated plant never raises it.
class LinkRule final : public BicycleRule {
 public:
  LinkRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kLink, config, facts, out) {}

  void OnState(const bus::State& s, Arrival arrival, std::int64_t now_ns) override;
  const Channel* Find(std::string_view /*subject*/) const override { return &link_; }
  Level Worst() const override { return link_.level(); }

 private:
  Channel link_;
  std::uint64_t errors_ = 0;            // link_errors at the last state
  std::int64_t errors_seen_ns_ = -1;    // when they last grew
};

}  // namespace riderless::monitor
