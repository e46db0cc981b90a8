#include "riderless/monitor/engine.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <numbers>

namespace riderless::monitor {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr std::int64_t kNever = INT64_MIN / 2;  // far in the past, safe to subtract from

double Ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }
double Sec(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

// Messages are built only when a level changes, never on the per-sample path.
[[gnu::format(printf, 1, 2)]] std::string Fmt(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return std::string(buf, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}

/// Who publishes one topic for one bicycle: the current source, the last other one heard,
/// and restarts.
struct Stream {
  bool seen = false;
  std::uint32_t source = 0;
  std::int64_t since_ns = 0;  ///< expected from (monitor start or bicycle first seen)
  std::int64_t last_ns = kNever;
  std::uint64_t last_seq = 0;
  bool has_seq = false;
  std::uint32_t other = 0;
  std::int64_t other_last_ns = kNever;
  std::int64_t restart_ns = kNever;
  std::uint32_t restart_from = 0;
  bool restart_by_sequence = false;
  std::uint64_t restarts = 0;
  std::int64_t restart_reported_ns = kNever;
  Channel channel;

  enum class Arrival { kSame, kFirst, kRestart, kSecond };

  /// `seq` is only checked for a sequence restart when has_sequence.
  Arrival Observe(std::uint32_t src, bool has_sequence, std::uint64_t seq, std::int64_t now,
                  std::int64_t second_window_ns) {
    if (!seen) {
      seen = true;
      source = src;
      last_ns = now;
      last_seq = seq;
      has_seq = has_sequence;
      return Arrival::kFirst;
    }
    if (src == source) {
      Arrival a = Arrival::kSame;
      // A restarted loop counts from 0 again; one step back is only a reordered sample.
      if (has_sequence && has_seq && seq < last_seq && (seq == 0 || last_seq - seq > 1)) {
        // The same process id counting from the start again: a restarted loop.
        restart_ns = now;
        restart_from = src;
        restart_by_sequence = true;
        ++restarts;
        a = Arrival::kRestart;
      }
      last_ns = now;
      last_seq = seq;
      has_seq = has_sequence;
      return a;
    }
    if (now - last_ns <= second_window_ns) {
      // The current source is still talking: a second publisher for this bicycle.
      other = src;
      other_last_ns = now;
      return Arrival::kSecond;
    }
    // The current source fell silent and a new one took over: a restart.
    restart_ns = now;
    restart_from = source;
    restart_by_sequence = false;
    ++restarts;
    other = source;
    other_last_ns = last_ns;
    source = src;
    last_ns = now;
    last_seq = seq;
    has_seq = has_sequence;
    return Arrival::kRestart;
  }
};

}  // namespace

std::string_view RuleName(Rule rule) {
  switch (rule) {
    case Rule::kSaturation: return "saturation";
    case Rule::kDeadline: return "deadline";
    case Rule::kRoll: return "roll";
    case Rule::kLiveness: return "liveness";
    case Rule::kGains: return "gains";
  }
  return "?";
}

/// The rules of one bicycle.
class BicycleRules {
 public:
  BicycleRules(Engine& engine, std::uint32_t id, std::int64_t since_ns)
      : engine_(engine),
        c_(engine.config()),
        id_(id),
        gap_window_(c_.deadline.window_ns, c_.period_ns),
        miss_window_(c_.deadline.window_ns, c_.period_ns),
        saturation_window_(c_.saturation.window_ns, c_.period_ns) {
    plant_.since_ns = since_ns;
    controller_.since_ns = since_ns;
  }

  void OnState(const bus::State& s, std::int64_t now) {
    const auto arrival = plant_.Observe(s.source_id, true, s.sequence_number, now, SecondWindow());
    if (arrival == Stream::Arrival::kSecond) {
      // A second plant: its samples say nothing about this bicycle's plant; only liveness.
      UpdateLiveness(plant_, "plant", now);
      return;
    }
    if (arrival == Stream::Arrival::kRestart || arrival == Stream::Arrival::kFirst) {
      ResetPlant(s);
    }
    if (arrival == Stream::Arrival::kRestart && ended_) {
      // After an orderly end, a new plant is the next run, not a restart.
      plant_.restart_ns = kNever;
      const bool changed = plant_.channel.Force(Level::kOk);
      Emit(Rule::kLiveness, plant_.channel, changed ? plant_.channel.previous() : Level::kOk,
           "plant", s.source_id, 0, now,
           Fmt("plant %u started a new run (the last one ended)", s.source_id));
    } else if (arrival == Stream::Arrival::kRestart) {
      ReportRestart(plant_, "plant", now);
    }
    UpdateLiveness(plant_, "plant", now);
    Roll(s, now);
    StateStream(s, now, arrival == Stream::Arrival::kSame);
    CommandDeadline(s, now);
    RunEnded(s, now);
  }

  /// The plant's last state came: its run is over, so neither it nor the controller owes the
  /// monitor anything more until a run starts again (a state without run_ended).
  bool ended() const { return ended_; }

  void OnCommand(const bus::Command& c, std::int64_t now) {
    const auto arrival = controller_.Observe(c.source_id, false, 0, now, SecondWindow());
    if (arrival == Stream::Arrival::kRestart) ReportRestart(controller_, "controller", now);
    UpdateLiveness(controller_, "controller", now);
    if (arrival == Stream::Arrival::kSecond) return;
    Saturation(c, now);
    Compute(c, now);
    Failsafe(c, now);
    Schedule(c, now);
  }

  void OnAck(const bus::GainScheduleAck& a, std::int64_t now) {
    const std::string schedule = a.schedule_id.str();
    if (a.accepted) {
      const bool changed = reject_.Force(Level::kOk);
      Emit(Rule::kGains, reject_, changed ? reject_.previous() : reject_.level(), schedule,
           a.source_id, static_cast<double>(a.request_id), now,
           Fmt("schedule '%s' accepted by controller %u (request %llu); active: '%s'",
               schedule.c_str(), a.source_id, static_cast<unsigned long long>(a.request_id),
               a.active_schedule_id.c_str()));
    } else {
      reject_until_ns_ = now + c_.gains.rejected_hold_ns;
      const bool changed = reject_.Force(Level::kWarn);
      Emit(Rule::kGains, reject_, changed ? reject_.previous() : reject_.level(), schedule,
           a.source_id, static_cast<double>(a.request_id), now,
           Fmt("schedule '%s' rejected by controller %u (request %llu): %s; still active: '%s'",
               schedule.c_str(), a.source_id, static_cast<unsigned long long>(a.request_id),
               a.reason.c_str(), a.active_schedule_id.c_str()));
    }
  }

  void Tick(std::int64_t now) {
    if (!ended_) {
      UpdateLiveness(plant_, "plant", now);
      if (c_.liveness.expect_controller || controller_.seen) {
        UpdateLiveness(controller_, "controller", now);
      }
    }
    // Windows expire and hold times run out even when no sample arrives.
    saturation_window_.Advance(now);
    ProposeSaturation(now, 0);
    miss_window_.Advance(now);
    ProposeMisses(now, -1);
    gap_window_.Advance(now);
    ProposeState(now, 0, 0);
    if (compute_.Propose(Level::kOk, now, c_.clear_hold_ns)) {
      Emit(Rule::kDeadline, compute_, compute_.previous(), "compute", controller_.source, 0, now,
           Fmt("controller compute time back under %.3f ms", Ms(c_.deadline.compute_warn_ns)));
    }
    const Level failsafe = now - failsafe_last_ns_ < 2 * c_.period_ns ? Level::kError : Level::kOk;
    if (failsafe_.Propose(failsafe, now, c_.clear_hold_ns)) {
      Emit(Rule::kLiveness, failsafe_, failsafe_.previous(), "controller-input",
           controller_.source, 0, now, "controller out of failsafe: states reach it again");
    }
    const Level clamp = now - clamped_last_ns_ < 2 * c_.period_ns ? Level::kWarn : Level::kOk;
    if (speed_.Propose(clamp, now, c_.gains.rejected_hold_ns)) {
      Emit(Rule::kGains, speed_, speed_.previous(), "speed-range", controller_.source, 0, now,
           Fmt("speed back inside the certified range of schedule '%s'", active_.c_str()));
    }
    if (reject_.level() == Level::kWarn && now >= reject_until_ns_ && reject_.Force(Level::kOk)) {
      Emit(Rule::kGains, reject_, reject_.previous(), active_, controller_.source, 0, now,
           Fmt("no rejected schedule for %.1f s; active: '%s'", Sec(c_.gains.rejected_hold_ns),
               active_.c_str()));
    }
  }

  const Channel* Find(Rule rule, std::string_view subject) const {
    switch (rule) {
      case Rule::kSaturation: return &saturation_;
      case Rule::kRoll: return &roll_;
      case Rule::kDeadline:
        if (subject == "command") return &misses_;
        if (subject == "state") return &state_;
        if (subject == "compute") return &compute_;
        return nullptr;
      case Rule::kLiveness:
        if (subject == "plant") return &plant_.channel;
        if (subject == "controller") return &controller_.channel;
        if (subject == "controller-input") return &failsafe_;
        return nullptr;
      case Rule::kGains:
        if (subject == "speed-range") return &speed_;
        return &reject_;
    }
    return nullptr;
  }

  Level Worst() const {
    Level w = Level::kOk;
    for (const Channel* ch : {&saturation_, &roll_, &misses_, &state_, &compute_, &plant_.channel,
                              &controller_.channel, &failsafe_, &speed_, &reject_}) {
      w = Max(w, ch->level());
    }
    return w;
  }

 private:
  std::int64_t SecondWindow() const { return c_.liveness.second_source_periods * c_.period_ns; }

  void Emit(Rule rule, const Channel& ch, Level previous, std::string subject,
            std::uint32_t source, double value, std::int64_t now, std::string message) {
    Event e;
    e.time_ns = now;
    e.bicycle_id = id_;
    e.rule = rule;
    e.level = ch.level();
    e.previous = previous;
    e.subject = std::move(subject);
    e.source_id = source;
    e.value = value;
    e.message = std::move(message);
    engine_.Emit(std::move(e));
  }

  void ResetPlant(const bus::State& s) {
    fallen_ = false;
    loop_closed_ = false;
    base_late_ = s.commands_late;
    base_missing_ = s.commands_missing;
    base_rejected_ = s.commands_rejected;
    last_sample_ns_ = s.sample_time_ns;
    last_seq_ = s.sequence_number;
  }

  // --- liveness ---------------------------------------------------------------------------

  void RunEnded(const bus::State& s, std::int64_t now) {
    if (!s.run_ended) {
      ended_ = false;
      return;
    }
    if (ended_) return;  // the plant says it more than once
    ended_ = true;
    const bool changed = plant_.channel.Force(Level::kOk);
    controller_.channel.Force(Level::kOk);
    Emit(Rule::kLiveness, plant_.channel, changed ? plant_.channel.previous() : Level::kOk,
         "plant", s.source_id, static_cast<double>(s.sequence_number), now,
         Fmt("plant %u ended its run after %llu periods (%s, roll %.2f°); silence from here on "
             "is no fault",
             s.source_id, static_cast<unsigned long long>(s.sequence_number),
             fallen_ ? "fallen" : "upright", s.phi * kRadToDeg));
  }

  /// A restart is news at once, whatever the level was: data flows again (so not STALE any
  /// more), but from a new process (WARN for restart_hold).
  void ReportRestart(Stream& st, const char* who, std::int64_t now) {
    const bool changed = st.channel.Force(Level::kWarn);
    // Restart after restart (a crash loop) is reported once per restart_hold, not each time;
    // the count goes on in the value.
    if (!changed && now - st.restart_reported_ns < c_.liveness.restart_hold_ns) return;
    st.restart_reported_ns = now;
    Emit(Rule::kLiveness, st.channel, changed ? st.channel.previous() : st.channel.level(), who,
         st.source, static_cast<double>(st.restarts), now, RestartMessage(st, who));
  }

  static std::string RestartMessage(const Stream& st, const char* who) {
    return st.restart_by_sequence
               ? Fmt("%s %u restarted: sequence number went back to %llu", who, st.source,
                     static_cast<unsigned long long>(st.last_seq))
               : Fmt("%s restarted: source %u replaced %u after %.1f ms of silence", who,
                     st.source, st.restart_from, Ms(st.restart_ns - st.other_last_ns));
  }

  void UpdateLiveness(Stream& st, const char* who, std::int64_t now) {
    const auto& l = c_.liveness;
    Level desired = Level::kOk;
    double value = 0;
    enum { kFine, kNever, kSilent, kRestart, kSecond } cause = kFine;
    if (!st.seen) {
      if (now - st.since_ns >= l.startup_grace_ns) {
        desired = Level::kStale;
        value = Sec(now - st.since_ns);
        cause = kNever;
      }
    } else {
      const std::int64_t silent = now - st.last_ns;
      value = Sec(silent);
      if (silent >= l.stale_periods * c_.period_ns) {
        desired = Level::kStale;
        cause = kSilent;
      } else if (silent >= l.warn_periods * c_.period_ns) {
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
    if (!st.channel.Propose(desired, now, c_.clear_hold_ns)) return;
    std::string msg;
    const Level level = st.channel.level();
    // Report the cause of the level now in force (after a hold it may be lower than the
    // proposal that started the hold).
    if (level == Level::kOk || (cause == kFine && level < st.channel.previous())) {
      msg = Fmt("%s %u publishing %s (last sample %.1f ms ago)", who, st.source,
                level == Level::kOk ? "normally" : "again", Ms(now - st.last_ns));
      value = Sec(now - st.last_ns);
    } else if (cause == kNever) {
      msg = Fmt("no %s for bicycle %u since the monitor started %.1f s ago (grace %.1f s)",
                who, id_, Sec(now - st.since_ns), Sec(l.startup_grace_ns));
    } else if (cause == kSecond) {
      msg = Fmt("second %s on the same topic for bicycle %u: sources %u and %u both publishing",
                who, id_, st.source, st.other);
      value = static_cast<double>(st.other);
    } else if (cause == kRestart || (cause == kFine && level == Level::kWarn)) {
      msg = RestartMessage(st, who);
      value = static_cast<double>(st.restarts);
    } else {
      msg = Fmt("%s %u silent for %.1f ms (%.1f periods; warn %d, stale %d)", who, st.source,
                Ms(now - st.last_ns), static_cast<double>(now - st.last_ns) / static_cast<double>(c_.period_ns),
                l.warn_periods, l.stale_periods);
    }
    Emit(Rule::kLiveness, st.channel, st.channel.previous(), who, st.source, value, now,
         std::move(msg));
  }

  // --- roll -------------------------------------------------------------------------------

  void Roll(const bus::State& s, std::int64_t now) {
    const auto& r = c_.roll;
    const double a = std::abs(s.phi);
    const bool newly_fallen = !fallen_ && a >= r.fallen_rad;
    if (newly_fallen) fallen_ = true;
    Level desired = a >= r.error_rad ? Level::kError : a >= r.warn_rad ? Level::kWarn : Level::kOk;
    // Hysteresis in value: a level holds while |φ| stays within the band under its threshold.
    const Level current = roll_.level();
    if (desired < current) {
      const double thr = current == Level::kError ? r.error_rad : r.warn_rad;
      if (a > thr - r.hysteresis_rad) desired = current;
    }
    const bool broken = !std::isfinite(s.phi);
    if (fallen_ || broken) desired = Level::kError;
    const bool changed = roll_.Propose(desired, now, c_.clear_hold_ns);
    if (!changed && !newly_fallen) return;
    std::string msg;
    if (broken) {
      msg = Fmt("phi is not finite (sequence %llu)", static_cast<unsigned long long>(s.sequence_number));
    } else if (newly_fallen) {
      msg = Fmt("fallen: |phi| = %.2f deg >= fall angle %.1f deg (sequence %llu)", a * kRadToDeg,
                r.fallen_rad * kRadToDeg, static_cast<unsigned long long>(s.sequence_number));
    } else if (roll_.level() == Level::kError) {
      msg = Fmt("|phi| = %.2f deg >= alarm %.1f deg", a * kRadToDeg, r.error_rad * kRadToDeg);
    } else if (roll_.level() == Level::kWarn) {
      msg = roll_.previous() < Level::kWarn
                ? Fmt("|phi| = %.2f deg >= warn %.1f deg", a * kRadToDeg, r.warn_rad * kRadToDeg)
                : Fmt("|phi| = %.2f deg back under alarm %.1f deg - %.1f", a * kRadToDeg,
                      r.error_rad * kRadToDeg, r.hysteresis_rad * kRadToDeg);
    } else {
      msg = Fmt("|phi| = %.2f deg back under warn %.1f deg - %.1f", a * kRadToDeg,
                r.warn_rad * kRadToDeg, r.hysteresis_rad * kRadToDeg);
    }
    Emit(Rule::kRoll, roll_, changed ? roll_.previous() : roll_.level(), "plant", s.source_id,
         s.phi, now, std::move(msg));
  }

  // --- deadline ---------------------------------------------------------------------------

  void StateStream(const bus::State& s, std::int64_t now, bool continuing) {
    std::int64_t gap = 0;
    std::int64_t jitter = 0;
    if (continuing && s.sequence_number > last_seq_) {
      gap = static_cast<std::int64_t>(s.sequence_number - last_seq_ - 1);
      const auto steps = static_cast<std::int64_t>(s.sequence_number - last_seq_);
      // Interval per step on the plant's clock, against the period.
      const std::int64_t interval = (s.sample_time_ns - last_sample_ns_) / steps;
      jitter = std::abs(interval - c_.period_ns);
      last_interval_ns_ = interval;
    }
    // A repeated sequence number with a newer stamp is the plant's handshake (state 0 once
    // a period until a controller answers, then state 0 again as the run's first period):
    // the stream starts afresh there, so the next interval is measured from the newest.
    const bool repeated = continuing && s.sequence_number == last_seq_ &&
                          s.sample_time_ns > last_sample_ns_;
    if (!continuing || repeated || s.sequence_number > last_seq_) {
      last_seq_ = s.sequence_number;
      last_sample_ns_ = s.sample_time_ns;
    }
    // A window cannot miss more states than it has periods (a jump of millions is one
    // discontinuity, not millions of losses).
    gap = std::min<std::int64_t>(gap, c_.deadline.window_ns / c_.period_ns);
    gap_window_.Add(now, static_cast<std::uint32_t>(gap), 1);
    ProposeState(now, jitter, gap);
  }

  void ProposeState(std::int64_t now, std::int64_t jitter, std::int64_t gap) {
    const auto& d = c_.deadline;
    const auto gaps = static_cast<std::int64_t>(gap_window_.hits());
    const Level by_gap = gaps >= d.state_gap_error ? Level::kError
                         : gaps >= d.state_gap_warn ? Level::kWarn
                                                    : Level::kOk;
    const Level by_jitter = jitter >= d.jitter_error_ns ? Level::kError
                            : jitter >= d.jitter_warn_ns ? Level::kWarn
                                                         : Level::kOk;
    const Level desired = Max(by_gap, by_jitter);
    if (!state_.Propose(desired, now, c_.clear_hold_ns)) return;
    std::string msg;
    double value;
    if (state_.level() == Level::kOk) {
      msg = Fmt("state stream regular again: no gap in the last %.1f s, interval %.3f ms",
                Sec(d.window_ns), Ms(last_interval_ns_));
      value = Sec(last_interval_ns_);
    } else if (by_jitter >= by_gap && jitter > 0) {
      msg = Fmt("state interval %.3f ms is %.3f ms off the %.3f ms period (warn %.3f, error %.3f)",
                Ms(last_interval_ns_), Ms(jitter), Ms(c_.period_ns), Ms(d.jitter_warn_ns),
                Ms(d.jitter_error_ns));
      value = Sec(jitter);
    } else {
      msg = Fmt("%lld states missing from the stream in the last %.1f s (this gap %lld; warn %d, "
                "error %d)",
                static_cast<long long>(gaps), Sec(d.window_ns), static_cast<long long>(gap),
                d.state_gap_warn, d.state_gap_error);
      value = static_cast<double>(gaps);
    }
    Emit(Rule::kDeadline, state_, state_.previous(), "state", plant_.source, value, now,
         std::move(msg));
  }

  void CommandDeadline(const bus::State& s, std::int64_t now) {
    // Counters may only grow for one plant; if one went down, start counting afresh.
    if (s.commands_late < base_late_ || s.commands_missing < base_missing_ ||
        s.commands_rejected < base_rejected_) {
      base_late_ = s.commands_late;
      base_missing_ = s.commands_missing;
      base_rejected_ = s.commands_rejected;
    }
    const std::uint64_t counted = (s.commands_late - base_late_) + (s.commands_missing - base_missing_) +
                                  (s.commands_rejected - base_rejected_);
    base_late_ = s.commands_late;
    base_missing_ = s.commands_missing;
    base_rejected_ = s.commands_rejected;
    const std::int64_t lat = s.command_latency_ns;
    if (lat >= 0) loop_closed_ = true;
    // Before the first command ever reached this plant (start-up, uncontrolled run) there is
    // no deadline to miss.
    if (!loop_closed_) return;
    last_latency_ns_ = lat;
    const std::uint64_t direct = (lat < 0 || lat > c_.budget_ns()) ? 1 : 0;
    const std::uint64_t misses = std::max(counted, direct);
    engine_summary_misses_ += misses;
    miss_window_.Add(now, static_cast<std::uint32_t>(std::min<std::uint64_t>(misses, 1'000'000)), 1);
    ProposeMisses(now, lat);
  }

  void ProposeMisses(std::int64_t now, std::int64_t lat) {
    const auto& d = c_.deadline;
    const auto misses = static_cast<std::int64_t>(miss_window_.hits());
    const Level desired = misses >= d.error_misses ? Level::kError
                          : misses >= d.warn_misses ? Level::kWarn
                                                    : Level::kOk;
    if (!misses_.Propose(desired, now, c_.clear_hold_ns)) return;
    if (lat == -1) lat = last_latency_ns_;
    std::string msg =
        misses_.level() == Level::kOk
            ? Fmt("no deadline miss in the last %.1f s (latency %.3f ms, budget %.3f ms)",
                  Sec(d.window_ns), Ms(lat), Ms(c_.budget_ns()))
            : Fmt("%lld commands late, missing or rejected in the last %.1f s (warn %d, error %d); "
                  "last state-to-command latency %s (budget %.3f ms)",
                  static_cast<long long>(misses), Sec(d.window_ns), d.warn_misses, d.error_misses,
                  lat < 0 ? "none: no command" : Fmt("%.3f ms", Ms(lat)).c_str(),
                  Ms(c_.budget_ns()));
    Emit(Rule::kDeadline, misses_, misses_.previous(), "command", controller_.source,
         static_cast<double>(misses), now, std::move(msg));
  }

  void Compute(const bus::Command& c, std::int64_t now) {
    const auto& d = c_.deadline;
    const std::int64_t t = c.compute_time_ns;
    const Level desired = t >= d.compute_error_ns ? Level::kError
                          : t >= d.compute_warn_ns ? Level::kWarn
                                                   : Level::kOk;
    if (!compute_.Propose(desired, now, c_.clear_hold_ns)) return;
    Emit(Rule::kDeadline, compute_, compute_.previous(), "compute", c.source_id, Sec(t), now,
         compute_.level() == Level::kOk
             ? Fmt("controller compute time %.3f ms back under warn %.3f ms", Ms(t),
                   Ms(d.compute_warn_ns))
             : Fmt("controller compute time %.3f ms (warn %.3f ms, error %.3f ms)", Ms(t),
                   Ms(d.compute_warn_ns), Ms(d.compute_error_ns)));
  }

  // --- saturation -------------------------------------------------------------------------

  void Saturation(const bus::Command& c, std::int64_t now) {
    saturation_window_.Add(now, c.saturated ? 1 : 0, 1);
    if (c.saturated) {
      ++saturated_total_;
      last_saturated_torque_ = c.torque_unsaturated;
    }
    ProposeSaturation(now, c.saturated ? 1 : 0);
  }

  void ProposeSaturation(std::int64_t now, int /*this_one*/) {
    const auto& s = c_.saturation;
    // Fraction of the window's time at the limit: saturated commands over the commands a
    // full window holds (so the very first command, saturated, is 1 %, not 100 %).
    const auto expected = static_cast<std::uint64_t>(s.window_ns / c_.period_ns);
    const double f = static_cast<double>(saturation_window_.hits()) /
                     static_cast<double>(std::max<std::uint64_t>({saturation_window_.total(), expected, 1}));
    const Level desired = f >= s.error_fraction ? Level::kError
                          : (f >= s.warn_fraction || (s.warn_on_any && saturation_window_.hits() > 0))
                              ? Level::kWarn
                              : Level::kOk;
    if (!saturation_.Propose(desired, now, c_.clear_hold_ns)) return;
    Emit(Rule::kSaturation, saturation_, saturation_.previous(), "controller", controller_.source,
         f, now,
         Fmt("%llu of %llu commands at the actuator limit in the last %.1f s (%.0f%%; warn %s, "
             "error %.0f%%); last saturated request %.3f N·m",
             static_cast<unsigned long long>(saturation_window_.hits()),
             static_cast<unsigned long long>(saturation_window_.total()), Sec(s.window_ns),
             100 * f, s.warn_on_any ? "any" : Fmt("%.0f%%", 100 * s.warn_fraction).c_str(),
             100 * s.error_fraction, last_saturated_torque_));
  }

  // --- controller state and gains ---------------------------------------------------------

  void Failsafe(const bus::Command& c, std::int64_t now) {
    if (!c.failsafe) return;
    failsafe_last_ns_ = now;
    if (failsafe_.Propose(Level::kError, now, c_.clear_hold_ns)) {
      Emit(Rule::kLiveness, failsafe_, failsafe_.previous(), "controller-input", c.source_id, 1,
           now, Fmt("controller %u in failsafe: no fresh valid state, torque forced to zero",
                    c.source_id));
    }
  }

  void Schedule(const bus::Command& c, std::int64_t now) {
    if (c.speed_clamped) {
      clamped_last_ns_ = now;
      if (speed_.Propose(Level::kWarn, now, c_.clear_hold_ns)) {
        Emit(Rule::kGains, speed_, speed_.previous(), "speed-range", c.source_id, 1, now,
             Fmt("speed outside the certified range of schedule '%s': clamped to its edge",
                 c.schedule_id.c_str()));
      }
    }
    if (active_known_ && c.schedule_id == std::string_view(active_)) return;
    std::string previous = active_;
    const bool first = !active_known_;
    active_ = c.schedule_id.str();
    active_known_ = true;
    Emit(Rule::kGains, reject_, reject_.level(), active_, c.source_id, 0, now,
         first ? Fmt("active schedule '%s' (controller %u)", active_.c_str(), c.source_id)
               : Fmt("active schedule '%s' (was '%s', controller %u)", active_.c_str(),
                     previous.c_str(), c.source_id));
  }

 public:
  std::uint64_t engine_summary_misses_ = 0;  ///< read and reset by the engine
  std::uint64_t saturated_total_ = 0;

 private:
  bool ended_ = false;  // the plant's last state said run_ended (see ended())
  Engine& engine_;
  const MonitorConfig& c_;
  std::uint32_t id_;

  Stream plant_, controller_;
  Channel roll_;
  bool fallen_ = false;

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

  Channel saturation_;
  SlidingWindow saturation_window_;
  double last_saturated_torque_ = 0;

  Channel failsafe_;
  std::int64_t failsafe_last_ns_ = kNever;

  Channel speed_;
  std::int64_t clamped_last_ns_ = kNever;
  Channel reject_;
  std::int64_t reject_until_ns_ = kNever;
  std::string active_;
  bool active_known_ = false;
};

/// The bus's own status for one topic (domain-wide, bicycle 0).
struct Engine::BusTopic {
  std::string topic;
  ReaderCounters last;
  bool had_writer = false;
  Channel liveness, deadline;
  SlidingWindow misses;
  BusTopic(std::string t, const MonitorConfig& c)
      : topic(std::move(t)), misses(c.deadline.window_ns, c.period_ns) {}
};

Engine::Engine(MonitorConfig config, std::int64_t start_ns, std::optional<std::uint32_t> bicycle_id)
    : config_(std::move(config)), start_ns_(start_ns), only_(bicycle_id) {
  Validate(config_, "monitor config");
  events_.reserve(64);
  if (only_) Find(*only_, start_ns);
}

Engine::~Engine() = default;

BicycleRules* Engine::Find(std::uint32_t id, std::int64_t now_ns) {
  if (last_ != nullptr && last_id_ == id) return last_;
  if (only_ && *only_ != id) return nullptr;
  auto it = bicycles_.find(id);
  if (it == bicycles_.end()) {
    it = bicycles_.emplace(id, std::make_unique<BicycleRules>(*this, id, now_ns)).first;
    summary_.bicycles = bicycles_.size();
  }
  last_id_ = id;
  last_ = it->second.get();
  return last_;
}

void Engine::OnState(const bus::State& s, std::int64_t now_ns) {
  BicycleRules* b = Find(s.bicycle_id, now_ns);
  if (b == nullptr) {
    ++summary_.ignored;
    return;
  }
  ++summary_.states;
  b->OnState(s, now_ns);
  summary_.deadline_misses += b->engine_summary_misses_;
  b->engine_summary_misses_ = 0;
}

void Engine::OnCommand(const bus::Command& c, std::int64_t now_ns) {
  BicycleRules* b = Find(c.bicycle_id, now_ns);
  if (b == nullptr) {
    ++summary_.ignored;
    return;
  }
  ++summary_.commands;
  const std::uint64_t before = b->saturated_total_;
  b->OnCommand(c, now_ns);
  summary_.saturated_commands += b->saturated_total_ - before;
}

void Engine::OnAck(const bus::GainScheduleAck& a, std::int64_t now_ns) {
  BicycleRules* b = Find(a.bicycle_id, now_ns);
  if (b == nullptr) {
    ++summary_.ignored;
    return;
  }
  ++summary_.acks;
  b->OnAck(a, now_ns);
}

void Engine::OnReaderStatus(std::string_view topic, const ReaderCounters& s, std::int64_t now) {
  BusTopic* t = nullptr;
  for (auto& x : bus_topics_) {
    if (x->topic == topic) t = x.get();
  }
  if (t == nullptr) {
    bus_topics_.push_back(std::make_unique<BusTopic>(std::string(topic), config_));
    t = bus_topics_.back().get();
    t->last = s;
  }
  const std::string subject = "bus/" + t->topic;
  // Liveness: the last matched writer went away (a clean shutdown, or a lease expired) —
  // no news once every bicycle's plant has said its run ended.
  if (s.matched_writers > 0) t->had_writer = true;
  const bool all_ended =
      !bicycles_.empty() &&
      std::all_of(bicycles_.begin(), bicycles_.end(), [](const auto& b) { return b.second->ended(); });
  const Level live =
      (t->had_writer && s.matched_writers == 0 && !all_ended) ? Level::kWarn : Level::kOk;
  if (t->liveness.Propose(live, now, config_.clear_hold_ns)) {
    Event e{now, 0, Rule::kLiveness, t->liveness.level(), t->liveness.previous(), subject, 0,
            static_cast<double>(s.matched_writers),
            live == Level::kWarn
                ? Fmt("no writer matched on %s any more (alive %d)", t->topic.c_str(), s.alive_writers)
                : Fmt("%d writer(s) matched on %s (alive %d)", s.matched_writers, t->topic.c_str(),
                      s.alive_writers)};
    Emit(std::move(e));
  }
  // DDS's own deadline-missed and sample-lost counters, summed over every instance; not
  // counted once no writer is matched (DDS goes on counting the deadline of a gone writer's
  // instance, which liveness already reports).
  const std::uint64_t inc = s.matched_writers == 0 ? 0 :
      (s.requested_deadline_missed >= t->last.requested_deadline_missed
           ? s.requested_deadline_missed - t->last.requested_deadline_missed
           : 0) +
      (s.samples_lost >= t->last.samples_lost ? s.samples_lost - t->last.samples_lost : 0);
  t->misses.Add(now, static_cast<std::uint32_t>(std::min<std::uint64_t>(inc, 1'000'000)), 1);
  t->last = s;
  const auto n = static_cast<std::int64_t>(t->misses.hits());
  const Level dl = n >= config_.deadline.bus_warn_misses ? Level::kWarn : Level::kOk;
  if (t->deadline.Propose(dl, now, config_.clear_hold_ns)) {
    Event e{now, 0, Rule::kDeadline, t->deadline.level(), t->deadline.previous(), subject, 0,
            static_cast<double>(n),
            Fmt("DDS reported %lld deadline misses or lost samples on %s in the last %.1f s "
                "(warn at %d)",
                static_cast<long long>(n), t->topic.c_str(), Sec(config_.deadline.window_ns),
                config_.deadline.bus_warn_misses)};
    Emit(std::move(e));
  }
}

void Engine::Tick(std::int64_t now_ns) {
  for (auto& [id, b] : bicycles_) b->Tick(now_ns);
}

void Engine::Emit(Event e) {
  summary_.worst = Max(summary_.worst, e.level);
  ++summary_.counts[static_cast<std::size_t>(e.rule)][static_cast<std::size_t>(e.level)];
  events_.push_back(std::move(e));
}

void Engine::TakeEvents(std::vector<Event>& out) {
  out.insert(out.end(), std::make_move_iterator(events_.begin()),
             std::make_move_iterator(events_.end()));
  events_.clear();
}

Level Engine::CurrentLevel(std::uint32_t bicycle_id, Rule rule, std::string_view subject) const {
  auto it = bicycles_.find(bicycle_id);
  if (it == bicycles_.end()) return Level::kOk;
  const Channel* ch = it->second->Find(rule, subject);
  return ch == nullptr ? Level::kOk : ch->level();
}

Level Engine::CurrentWorst() const {
  Level w = Level::kOk;
  for (const auto& [id, b] : bicycles_) w = Max(w, b->Worst());
  for (const auto& t : bus_topics_) w = Max(w, Max(t->liveness.level(), t->deadline.level()));
  return w;
}

}  // namespace riderless::monitor
