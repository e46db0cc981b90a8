#include "rules/liveness.h"

#include "rules/format.h"

namespace riderless::monitor {
namespace {

std::string RestartMessage(const LivenessRule::Stream& st, const char* who) {
  return st.restart_by_sequence
             ? Fmt("%s %u restarted: sequence number went back to %llu", who, st.source,
                   static_cast<unsigned long long>(st.last_seq))
             : Fmt("%s restarted: source %u replaced %u after %.1f ms of silence", who,
                   st.source, st.restart_from, Ms(st.restart_ns - st.other_last_ns));
}

}  // namespace

LivenessRule::Stream::Stream(std::int64_t since)
    : since_ns(since),
      last_ns(kNever),
      other_last_ns(kNever),
      restart_ns(kNever),
      restart_reported_ns(kNever) {}

void LivenessRule::Stream::Heard(std::uint32_t src, bool has_sequence, std::uint64_t seq,
                                 std::int64_t now) {
  source = src;
  last_ns = now;
  last_seq = seq;
  has_seq = has_sequence;
}

void LivenessRule::Stream::Restarted(std::uint32_t from, bool by_sequence, std::int64_t now) {
  restart_ns = now;
  restart_from = from;
  restart_by_sequence = by_sequence;
  ++restarts;
}

Arrival LivenessRule::Stream::Observe(std::uint32_t src, bool has_sequence, std::uint64_t seq,
                                      std::int64_t now, std::int64_t second_window_ns) {
  if (!seen) {
    seen = true;
    Heard(src, has_sequence, seq, now);
    return Arrival::kFirst;
  }
  if (src == source) {
    Arrival a = Arrival::kSame;
    // A restarted loop counts from 0 again; one step back is only a reordered sample.
    if (has_sequence && has_seq && seq < last_seq && (seq == 0 || last_seq - seq > 1)) {
      // The same process id counting from the start again: a restarted loop.
      Restarted(src, true, now);
      a = Arrival::kRestart;
    }
    Heard(src, has_sequence, seq, now);
    return a;
  }
  if (now - last_ns <= second_window_ns) {
    // The current source is still talking: a second publisher for this bicycle.
    other = src;
    other_last_ns = now;
    return Arrival::kSecond;
  }
  // The current source fell silent and a new one took over: a restart.
  Restarted(source, false, now);
  other = source;
  other_last_ns = last_ns;
  Heard(src, has_sequence, seq, now);
  return Arrival::kRestart;
}

LivenessRule::LivenessRule(const MonitorConfig& config, BicycleFacts& facts, RuleOutput& out,
                           std::int64_t since_ns)
    : BicycleRule(Rule::kLiveness, config, facts, out),
      plant_(since_ns),
      controller_(since_ns),
      failsafe_last_ns_(kNever) {}

std::int64_t LivenessRule::SecondWindow() const {
  return config().liveness.second_source_periods * config().period_ns;
}

Arrival LivenessRule::ObserveState(const bus::State& s, std::int64_t now) {
  const Arrival arrival = plant_.Observe(s.source_id, true, s.sequence_number, now, SecondWindow());
  facts().plant_source = plant_.source;
  if (arrival == Arrival::kSecond) {
    // A second plant: its samples say nothing about this bicycle's plant; only liveness.
    Update(plant_, "plant", now);
    return arrival;
  }
  if (arrival == Arrival::kRestart && facts().ended) {
    // After an orderly end, a new plant is the next run, not a restart.
    plant_.restart_ns = kNever;
    const bool changed = plant_.channel.Force(Level::kOk);
    Emit(plant_.channel, changed ? plant_.channel.previous() : Level::kOk, "plant", s.source_id,
         0, now, Fmt("plant %u started a new run (the last one ended)", s.source_id));
  } else if (arrival == Arrival::kRestart) {
    ReportRestart(plant_, "plant", now);
  }
  Update(plant_, "plant", now);
  return arrival;
}

Arrival LivenessRule::ObserveCommand(const bus::Command& c, std::int64_t now) {
  const Arrival arrival = controller_.Observe(c.source_id, false, 0, now, SecondWindow());
  facts().controller_source = controller_.source;
  if (arrival == Arrival::kRestart) ReportRestart(controller_, "controller", now);
  Update(controller_, "controller", now);
  return arrival;
}

void LivenessRule::OnState(const bus::State& s, Arrival /*arrival*/, std::int64_t now) {
  // The plant's last state came: its run is over, so neither it nor the controller owes the
  // monitor anything more until a run starts again (a state without run_ended).
  if (!s.run_ended) {
    facts().ended = false;
    return;
  }
  if (facts().ended) return;  // the plant says it more than once
  facts().ended = true;
  const bool changed = plant_.channel.Force(Level::kOk);
  controller_.channel.Force(Level::kOk);
  Emit(plant_.channel, changed ? plant_.channel.previous() : Level::kOk, "plant", s.source_id,
       static_cast<double>(s.sequence_number), now,
       Fmt("plant %u ended its run after %llu periods (%s, roll %.2f°); silence from here on "
           "is no fault",
           s.source_id, static_cast<unsigned long long>(s.sequence_number),
           facts().fallen ? "fallen" : "upright", s.phi * kRadToDeg));
}

void LivenessRule::OnCommand(const bus::Command& c, std::int64_t now) {
  if (!c.failsafe) return;
  failsafe_last_ns_ = now;
  if (failsafe_.Propose(Level::kError, now, config().clear_hold_ns)) {
    Emit(failsafe_, failsafe_.previous(), "controller-input", c.source_id, 1, now,
         Fmt("controller %u in failsafe: no fresh valid state, torque forced to zero",
             c.source_id));
  }
}

void LivenessRule::Tick(std::int64_t now) {
  if (!facts().ended) {
    Update(plant_, "plant", now);
    if (config().liveness.expect_controller || controller_.seen) {
      Update(controller_, "controller", now);
    }
  }
  const Level failsafe =
      now - failsafe_last_ns_ < 2 * config().period_ns ? Level::kError : Level::kOk;
  if (failsafe_.Propose(failsafe, now, config().clear_hold_ns)) {
    Emit(failsafe_, failsafe_.previous(), "controller-input", controller_.source, 0, now,
         "controller out of failsafe: states reach it again");
  }
}

const Channel* LivenessRule::Find(std::string_view subject) const {
  if (subject == "plant") return &plant_.channel;
  if (subject == "controller") return &controller_.channel;
  if (subject == "controller-input") return &failsafe_;
  return nullptr;
}

Level LivenessRule::Worst() const {
  return Max(plant_.channel.level(), Max(controller_.channel.level(), failsafe_.level()));
}

/// A restart is news at once, whatever the level was: data flows again (so not STALE any
/// more), but from a new process (WARN for restart_hold).
void LivenessRule::ReportRestart(Stream& st, const char* who, std::int64_t now) {
  const bool changed = st.channel.Force(Level::kWarn);
  // Restart after restart (a crash loop) is reported once per restart_hold, not each time;
  // the count goes on in the value.
  if (!changed && now - st.restart_reported_ns < config().liveness.restart_hold_ns) return;
  st.restart_reported_ns = now;
  Emit(st.channel, changed ? st.channel.previous() : st.channel.level(), who, st.source,
       static_cast<double>(st.restarts), now, RestartMessage(st, who));
}

void LivenessRule::Update(Stream& st, const char* who, std::int64_t now) {
  const auto& l = config().liveness;
  const std::int64_t period = config().period_ns;
  Level desired = Level::kOk;
  double value = 0;
  enum { kFine, kNeverSeen, kSilent, kRestart, kSecond } cause = kFine;
  if (!st.seen) {
    if (now - st.since_ns >= l.startup_grace_ns) {
      desired = Level::kStale;
      value = Sec(now - st.since_ns);
      cause = kNeverSeen;
    }
  } else {
    const std::int64_t silent = now - st.last_ns;
    value = Sec(silent);
    if (silent >= l.stale_periods * period) {
      desired = Level::kStale;
      cause = kSilent;
    } else if (silent >= l.warn_periods * period) {
      desired = Level::kWarn;
      cause = kSilent;
    }
    if (now - st.restart_ns < l.restart_hold_ns && desired < Level::kWarn) {
      desired = Level::kWarn;
      cause = kRestart;
    }
    if (now - st.other_last_ns <= SecondWindow() && st.other != st.source) {
      desired = Max(desired, Level::kError);
      if (desired == Level::kError) cause = kSecond;
    }
  }
  if (!st.channel.Propose(desired, now, config().clear_hold_ns)) return;
  std::string msg;
  const Level level = st.channel.level();
  const std::uint32_t id = facts().bicycle_id;
  // Report the cause of the level now in force (after a hold it may be lower than the
  // proposal that started the hold).
  if (level == Level::kOk || (cause == kFine && level < st.channel.previous())) {
    msg = Fmt("%s %u publishing %s (last sample %.1f ms ago)", who, st.source,
              level == Level::kOk ? "normally" : "again", Ms(now - st.last_ns));
    value = Sec(now - st.last_ns);
  } else if (cause == kNeverSeen) {
    msg = Fmt("no %s for bicycle %u since the monitor started %.1f s ago (grace %.1f s)", who, id,
              Sec(now - st.since_ns), Sec(l.startup_grace_ns));
  } else if (cause == kSecond) {
    msg = Fmt("second %s on the same topic for bicycle %u: sources %u and %u both publishing",
              who, id, st.source, st.other);
    value = static_cast<double>(st.other);
  } else if (cause == kRestart || (cause == kFine && level == Level::kWarn)) {
    msg = RestartMessage(st, who);
    value = static_cast<double>(st.restarts);
  } else {
    msg = Fmt("%s %u silent for %.1f ms (%.1f periods; warn %d, stale %d)", who, st.source,
              Ms(now - st.last_ns), static_cast<double>(now - st.last_ns) / static_cast<double>(period),
              l.warn_periods, l.stale_periods);
  }
  Emit(st.channel, st.channel.previous(), who, st.source, value, now, std::move(msg));
}

}  // namespace riderless::monitor
