#pragma once

#include <string>

#include "riderless/monitor/rule.h"

namespace riderless::monitor {

/// The bus's own status for one topic, domain-wide (bicycle 0, subject "bus/<topic>"):
/// liveness (WARN when the last matched writer went away before every run ended) and
/// deadline (WARN on DDS's own deadline-missed and sample-lost counters in the window).
class BusTopicRule {
 public:
  BusTopicRule(std::string topic, const MonitorConfig& config, RuleOutput& out);

  const std::string& topic() const { return topic_; }
  /// The reader's status, polled periodically. `all_ended`: every bicycle's run has ended.
  void OnReaderStatus(const ReaderCounters& status, bool all_ended, std::int64_t now_ns);
  Level Worst() const { return Max(liveness_.level(), deadline_.level()); }

 private:
  std::string topic_;
  const MonitorConfig& config_;
  RuleOutput& out_;
  ReaderCounters last_;
  bool seen_ = false;
  bool had_writer_ = false;
  Channel liveness_, deadline_;
  SlidingWindow misses_;
};

}  // namespace riderless::monitor
