#include "rules/bus_topic.h"

#include <algorithm>

#include "rules/format.h"

namespace riderless::monitor {

BusTopicRule::BusTopicRule(std::string topic, const MonitorConfig& config, RuleOutput& out)
    : topic_(std::move(topic)),
      config_(config),
      out_(out),
      misses_(config.deadline.window_ns, config.period_ns) {}

void BusTopicRule::OnReaderStatus(const ReaderCounters& s, bool all_ended, std::int64_t now) {
  if (!seen_) {
    seen_ = true;
    last_ = s;
  }
  const std::string subject = "bus/" + topic_;
  // Liveness: the last matched writer went away (a clean shutdown, or a lease expired) —
  // no news once every bicycle's plant has said its run ended.
  if (s.matched_writers > 0) had_writer_ = true;
  const Level live = (had_writer_ && s.matched_writers == 0 && !all_ended) ? Level::kWarn : Level::kOk;
  if (liveness_.Propose(live, now, config_.clear_hold_ns)) {
    out_.Emit(Event{now, 0, Rule::kLiveness, liveness_.level(), liveness_.previous(), subject, 0,
                    static_cast<double>(s.matched_writers),
                    live == Level::kWarn
                        ? Fmt("no writer matched on %s any more (alive %d)", topic_.c_str(),
                              s.alive_writers)
                        : Fmt("%d writer(s) matched on %s (alive %d)", s.matched_writers,
                              topic_.c_str(), s.alive_writers)});
  }
  // DDS's own deadline-missed and sample-lost counters, summed over every instance; not
  // counted once no writer is matched (DDS goes on counting the deadline of a gone writer's
  // instance, which liveness already reports).
  const auto grown = [](std::uint64_t now_count, std::uint64_t before) {
    return now_count >= before ? now_count - before : 0;
  };
  const std::uint64_t inc =
      s.matched_writers == 0
          ? 0
          : grown(s.requested_deadline_missed, last_.requested_deadline_missed) +
                grown(s.samples_lost, last_.samples_lost);
  misses_.Add(now, static_cast<std::uint32_t>(std::min<std::uint64_t>(inc, 1'000'000)), 1);
  last_ = s;
  const auto n = static_cast<std::int64_t>(misses_.hits());
  const Level dl = n >= config_.deadline.bus_warn_misses ? Level::kWarn : Level::kOk;
  if (deadline_.Propose(dl, now, config_.clear_hold_ns)) {
    out_.Emit(Event{now, 0, Rule::kDeadline, deadline_.level(), deadline_.previous(), subject, 0,
                    static_cast<double>(n),
                    Fmt("DDS reported %lld deadline misses or lost samples on %s in the last "
                        "%.1f s (warn at %d)",
                        static_cast<long long>(n), topic_.c_str(), Sec(config_.deadline.window_ns),
                        config_.deadline.bus_warn_misses)});
  }
}

}  // namespace riderless::monitor
