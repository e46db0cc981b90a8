#include "bus_command_source.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace riderless::plant {

BusCommandSource::BusCommandSource(bus::Participant& participant, const Plant& plant,
                                   std::uint32_t bicycle_id, std::string model_name,
                                   double actuator_limit, CommandDeadline deadline,
                                   std::uint32_t source_id)
    : arbiter_([&] {
        ArbiterConfig c;
        c.late_max_age_periods = deadline.late_max_age_periods(0.0);
        return c;
      }()),
      states_(participant.CreateWriter<bus::State>({.bicycle_id = bicycle_id})),
      statuses_(participant.CreateWriter<bus::PlantStatus>({.bicycle_id = bicycle_id})),
      // Only this bicycle's commands, each with its writer, named ahead of the loop's takes;
      // no DDS deadline (the command window is the loop's own; the monitor counts DDS's).
      commands_(participant.CreateReader<bus::Command>(
          {.bicycle_id = bicycle_id, .name_writers_ahead = true, .request_deadline = false})),
      plant_(plant),
      deadline_(deadline) {
  out_.bicycle_id = bicycle_id;
  out_.source_id = source_id;
  bus::PlantStatus fixed;
  fixed.bicycle_id = bicycle_id;
  fixed.source_id = source_id;
  fixed.model_name = model_name;
  fixed.actuator_limit = actuator_limit;
  status_ = std::make_unique<PlantStatusPublisher>(*statuses_, fixed);
}

void BusCommandSource::OfferStatus(const PlantState& s, std::uint64_t sequence) {
  facts_.state_sequence_number = sequence;
  facts_.commands_late = late_;
  facts_.commands_missing = missing_;
  facts_.commands_rejected = rejected_;
  facts_.link_errors = s.link_errors;
  facts_.commander = arbiter_.commander();
  facts_.commander_source_id = arbiter_.commander_source_id();
  facts_.commander_changes = arbiter_.counts().changes;
  facts_.foreign_commands = arbiter_.counts().foreign;
  facts_.foreign_writer = arbiter_.last_disagreeing();
  status_->Offer(facts_);
}

void BusCommandSource::Publish(const PlantState& s, std::uint64_t sequence) {
  const PeriodRecord& last = plant_.last_period();
  out_.sequence_number = sequence;
  out_.sample_time_ns = period_start_ns_;
  out_.phi = s.phi;
  out_.delta = s.delta;
  out_.phi_dot = s.phi_dot;
  out_.delta_dot = s.delta_dot;
  out_.speed = s.v;
  out_.applied_torque = last.u_applied;
  out_.roll_disturbance = last.t_phi;
  out_.command_latency_ns = last_latency_ns_;
  out_.link_lost = s.link_lost;
  if (!states_->Write(out_)) ++states_dropped_;
  state_written_ns_ = bus::MonotonicNowNs();
  // After the state and its stamp: the status's comparison is no part of the state's leg.
  OfferStatus(s, sequence);
}

void BusCommandSource::SetCommandLegs(const bus::Command& c, std::int64_t taken_ns,
                                      CommandSample::Legs& legs) {
  // The controller's times are whatever a sample says: in double, so that absurd values give
  // absurd legs rather than a signed overflow (undefined behaviour).
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  legs.to_controller_us = us(c.sent_time_ns) - us(c.compute_time_ns) - us(c.state_sample_time_ns);
  legs.compute_us = us(c.compute_time_ns);
  legs.to_plant_us = us(taken_ns) - us(c.sent_time_ns);
}

void BusCommandSource::OfferAll() {
  while (commands_->Take(in_, info_)) {
    if (in_.bicycle_id != out_.bicycle_id) continue;
    arbiter_.Offer(info_.writer, in_, bus::MonotonicNowNs());
  }
}

void BusCommandSource::BeginPeriod(std::uint64_t sequence) {
  // Commands that came after the last decision still vet (or condemn) their writers.
  OfferAll();
  // The arbiter tells states apart by sample time too (the handshake repeats state 0): it
  // must increase, whatever the caller's clock did.
  if (period_start_ns_ <= last_begin_ns_) period_start_ns_ = last_begin_ns_ + 1;
  last_begin_ns_ = period_start_ns_;
  arbiter_.BeginPeriod(sequence, period_start_ns_);
}

CommandSample BusCommandSource::Command(const PlantState& state) {
  if (period_start_ns_ == 0) period_start_ns_ = bus::MonotonicNowNs();
  const std::uint64_t seq = state.period;
  period_ = seq;
  if (deadline_.uncontrolled) {
    Publish(state, seq);
    return {CommandSample::Status::kFresh, 0.0, 0.0};
  }
  BeginPeriod(seq);
  arbiter_.SetLateMaxAge(deadline_.late_max_age_periods(state.v));
  Publish(state, seq);
  const std::int64_t until =
      deadline_.lockstep ? bus::MonotonicNowNs() + deadline_.lockstep_timeout_ns
                         : period_start_ns_ + deadline_.period_ns - deadline_.guard_ns;
  CommandSample result;
  result.legs.state_out_us = static_cast<double>(state_written_ns_ - period_start_ns_) / 1e3;
  result.period_start_ns = period_start_ns_;
  // Until the one in charge answers this state: a standby's answer is the period's command
  // only if it does not (a kill costs no period), so the wait goes on to the deadline then.
  for (;;) {
    OfferAll();
    if (arbiter_.commander_answered()) break;
    const std::int64_t now = bus::MonotonicNowNs();
    if (now >= until) break;
    (void)commands_->Wait(std::chrono::nanoseconds(until - now));  // OfferAll says what came
  }
  const Decision& d = arbiter_.Decide();
  if (d.outcome == Outcome::kFailover) NoteTakeover(d);
  if (d.fresh()) {
    result.status = CommandSample::Status::kFresh;
    last_latency_ns_ = d.taken_ns - period_start_ns_;
    result.latency_us = static_cast<double>(last_latency_ns_) / 1e3;
    SetCommandLegs(d.command, d.taken_ns, result.legs);
  } else if (d.applied()) {
    // An answer to an older state, or the commander's failsafe zero: applied, but late.
    result.status = CommandSample::Status::kLate;
    ++late_;
    const bool failsafe = d.outcome == Outcome::kFailsafe;
    // How late: from the state it answers (an earlier one, on this clock) to its taking.
    last_latency_ns_ = failsafe ? -1 : d.taken_ns - d.command.state_sample_time_ns;
    result.latency_us = failsafe ? 0.0 : static_cast<double>(last_latency_ns_) / 1e3;
    if (!failsafe) SetCommandLegs(d.command, d.taken_ns, result.legs);
  } else {
    result.status = CommandSample::Status::kMissing;
    ++missing_;
    last_latency_ns_ = -1;
  }
  result.torque = d.applied() ? d.command.torque : 0.0;
  ShareView();
  return result;
}

int CommandDeadline::late_max_age_periods(double v) const noexcept {
  const auto budget_ns = static_cast<std::int64_t>(staleness.At(v) * 1e9);
  const std::int64_t periods = period_ns > 0 ? budget_ns / period_ns : 0;
  return static_cast<int>(std::clamp<std::int64_t>(
      periods, 0, static_cast<std::int64_t>(CommandArbiter::kRecentStates) - 1));
}

bool BusCommandSource::Handshake(const PlantState& initial, std::int64_t timeout_ns) {
  // State 0, the initial state, published once a period until a controller answers it within
  // the period. The run then starts with state 0 again (a controller answers a repeated 0 as
  // new), so the handshake looks to everyone like the run's first period, repeated. Each
  // period is decided at its end, not at the first answer: of a primary and a standby that
  // both answer it, the stronger takes charge.
  // A controller slower than a period still closes the loop (its commands are then late
  // every period, and counted so): when answers come after their period, the periods of the
  // handshake grow, up to four — below a controller's 5-period failsafe on silent states —
  // or, over a slower link, up to the staleness budget and a period.
  const std::int64_t end = bus::MonotonicNowNs() + timeout_ns;
  std::int64_t window = deadline_.period_ns;
  std::uint64_t late_seen = 0;
  bool answered = false;
  while (!answered && bus::MonotonicNowNs() < end) {
    period_start_ns_ = bus::MonotonicNowNs();
    BeginPeriod(0);
    if (const ArbiterCounts& c = arbiter_.counts(); c.after_deadline + c.older_state > late_seen) {
      late_seen = c.after_deadline + c.older_state;
      window = std::min(2 * window, std::max(4 * deadline_.period_ns,
                                             static_cast<std::int64_t>(deadline_.staleness.Max() * 1e9) +
                                                 deadline_.period_ns));
    }
    Publish(initial, 0);
    const std::int64_t until = std::min(end, period_start_ns_ + window);
    for (std::int64_t now = bus::MonotonicNowNs(); now < until; now = bus::MonotonicNowNs()) {
      if (commands_->Wait(std::chrono::nanoseconds(until - now))) OfferAll();
    }
    answered = arbiter_.Decide().outcome == Outcome::kFirstCharge;
    ShareView();
  }
  period_start_ns_ = 0;
  return answered;
}

void BusCommandSource::NoteTakeover(const Decision& d) {
  if (takeovers_seen_ < kMaxTakeovers) {
    takeovers_[takeovers_seen_] = {period_, period_start_ns_, d.writer,
                                   arbiter_.commander_source_id(),
                                   arbiter_.commander_strength(), d.previous};
  }
  ++takeovers_seen_;
  takeovers_seen_atomic_.store(takeovers_seen_, std::memory_order_release);
}

void BusCommandSource::ShareView() noexcept {
  std::unique_lock lock(view_mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;  // a reader is copying: the next period shares
  view_.counts = arbiter_.counts();
  view_.n_writers = arbiter_.Writers(view_.writers);
  view_.commander = arbiter_.commander();
  view_.commander_source_id = arbiter_.commander_source_id();
  view_.commander_strength = arbiter_.commander_strength();
  view_.last_disagreeing = arbiter_.last_disagreeing();
}

ArbiterView BusCommandSource::View() const {
  std::lock_guard lock(view_mutex_);
  return view_;
}

void BusCommandSource::PublishFinal(const PlantState& state, std::int64_t sample_time_ns) {
  period_start_ns_ = sample_time_ns;
  out_.run_ended = true;
  // The state topic is best effort: said three times (the same sample; readers drop the
  // repeats by sequence number), so that one lost datagram does not turn an orderly end into
  // a controller failing safe and a monitor calling the plant silent.
  for (int i = 0; i < 3; ++i) {
    if (i > 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    Publish(state, state.period);
  }
}

}  // namespace riderless::plant
