#pragma once

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// Deadlines against the period, on three subjects:
///  - "command": commands late, missing or rejected at the plant in the last window (the
///    plant's counters and its state-to-command latency against the budget);
///  - "state": states missing from the stream, and the stream's interval off the period
///    (jitter), both on the plant's clock;
///  - "compute": the controller's compute time per period.
class DeadlineRule final : public BicycleRule {
 public:
  DeadlineRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out)
      : BicycleRule(Rule::kDeadline, config, facts, out),
        gap_window_(config.deadline.window_ns, config.period_ns),
        miss_window_(config.deadline.window_ns, config.period_ns) {}

  void OnState(const bus::State& s, Arrival arrival, std::int64_t now_ns) override;
  void OnCommand(const bus::Command& c, std::int64_t now_ns) override;
  void Tick(std::int64_t now_ns) override;
  const Channel* Find(std::string_view subject) const override;
  Level Worst() const override;

 private:
  void StateStream(const bus::State& s, std::int64_t now, bool continuing);
  void ProposeState(std::int64_t now, std::int64_t jitter, std::int64_t gap);
  void CommandMisses(const bus::State& s, std::int64_t now);
  /// `lat` -1: the last latency seen.
  void ProposeMisses(std::int64_t now, std::int64_t lat);

  Channel state_;
  std::uint64_t last_seq_ = 0;
  std::int64_t last_sample_ns_ = 0;
  std::int64_t last_interval_ns_ = 0;
  SlidingWindow gap_window_;

  Channel misses_;
  bool loop_closed_ = false;
  std::uint64_t base_late_ = 0, base_missing_ = 0, base_rejected_ = 0;
  std::int64_t last_latency_ns_ = -1;
  SlidingWindow miss_window_;

  Channel compute_;
};

}  // namespace riderless::monitor
