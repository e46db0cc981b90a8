#include "riderless/monitor/monitor_loop.h"

#include <algorithm>
#include <cstddef>
#include <utility>

#include "riderless/bus/topics.h"

namespace riderless::monitor {

bus::Health ToHealth(const Event& e, std::uint32_t source_id) {
  bus::Health h;
  h.bicycle_id = e.bicycle_id;
  h.source_id = source_id;
  h.time_ns = e.time_ns;
  h.rule = RuleName(e.rule);
  h.level = e.level;
  h.subject = e.subject;
  h.value = e.value;
  h.message = e.message;
  return h;
}

MonitorLoop::MonitorLoop(MonitorLoopOptions options, MonitorInputs& inputs,
                         MonitorOutputs& outputs)
    : options_(std::move(options)),
      inputs_(inputs),
      outputs_(outputs),
      engine_(options_.config, options_.start_ns, options_.bicycle_id) {
  events_.reserve(64);  // a period rarely changes more levels: no allocation in RunOnce
}

bool MonitorLoop::RunOnce() {
  // The periods are counted from the first call, not from construction: the process sets up
  // its readers and HTTP server in between.
  if (!started_) {
    next_ns_ = inputs_.NowNs();
    started_ = true;
  }
  next_ns_ += options_.config.period_ns;
  inputs_.SleepUntil(next_ns_);

  // The readers' status before their samples: a writer's last samples reach the reader before
  // its unmatching does, so a status that says the writer is gone comes with every sample it
  // sent, the plant's "run ended" among them. Read after the takes, an unmatching that landed
  // in between (a monitor thread preempted on a busy host) was a liveness WARN for a plant
  // that had ended its run in order, never cleared before the monitor stopped.
  const ReaderCounters state_status = inputs_.StateReaderStatus();
  const ReaderCounters command_status = inputs_.CommandReaderStatus();
  const auto states = inputs_.TakeStates();
  const auto statuses = inputs_.TakeStatuses();
  const auto commands = inputs_.TakeCommands();
  const auto acks = inputs_.TakeAcks();
  Feed(states, statuses, commands, acks);
  const std::int64_t now = inputs_.NowNs();
  engine_.OnReaderStatus(bus::Topic<bus::State>::kSpec.name, state_status, now);
  engine_.OnReaderStatus(bus::Topic<bus::Command>::kSpec.name, command_status, now);
  engine_.Tick(now);
  engine_.TakeEvents(events_);

  outputs_.OnPeriod(MonitorPeriod{.now_ns = now,
                                  .states = states,
                                  .statuses = statuses,
                                  .commands = commands,
                                  .acks = acks,
                                  .events = events_,
                                  .summary = &engine_.summary(),
                                  .worst = engine_.CurrentWorst()});
  Publish();
  events_.clear();
  return now < options_.end_ns;
}

// The rules see the four topics in the order the monitor took their samples: a command is
// judged after the state it answers when it came after it, and after the plant's status
// that named the controller in charge when that came first.
void MonitorLoop::Feed(std::span<const Taken<bus::State>> s,
                       std::span<const Taken<bus::PlantStatus>> p,
                       std::span<const Taken<bus::Command>> c,
                       std::span<const Taken<bus::GainScheduleAck>> a) {
  std::size_t i = 0, h = 0, j = 0, k = 0;
  constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::max();
  while (i < s.size() || h < p.size() || j < c.size() || k < a.size()) {
    const std::int64_t ts_s = i < s.size() ? s[i].t : kNone;
    const std::int64_t ts_p = h < p.size() ? p[h].t : kNone;
    const std::int64_t ts_c = j < c.size() ? c[j].t : kNone;
    const std::int64_t ts_a = k < a.size() ? a[k].t : kNone;
    const std::int64_t first = std::min({ts_s, ts_p, ts_c, ts_a});
    if (ts_s == first) {
      engine_.OnState(s[i].sample, ts_s), ++i;
    } else if (ts_p == first) {
      engine_.OnStatus(p[h].sample, ts_p), ++h;
    } else if (ts_c == first) {
      engine_.OnCommand(c[j].sample, ts_c), ++j;
    } else {
      engine_.OnAck(a[k].sample, ts_a), ++k;
    }
  }
}

void MonitorLoop::Publish() {
  for (const Event& e : events_) {
    if (!outputs_.WriteHealth(ToHealth(e, options_.source_id))) ++health_dropped_;
  }
}

}  // namespace riderless::monitor
