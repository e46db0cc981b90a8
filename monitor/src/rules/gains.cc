#include "rules/gains.h"

#include "rules/format.h"

namespace riderless::monitor {

void GainsRule::OnCommand(const bus::Command& c, std::int64_t now) {
  if (c.speed_clamped) {
    clamped_last_ns_ = now;
    if (speed_.Propose(Level::kWarn, now, config().clear_hold_ns)) {
      Emit(speed_, speed_.previous(), "speed-range", c.source_id, 1, now,
           Fmt("speed outside the certified range of schedule '%s': clamped to its edge",
               c.schedule_id.c_str()));
    }
  }
  if (active_known_ && c.schedule_id == std::string_view(active_)) return;
  std::string previous = active_;
  const bool first = !active_known_;
  active_ = c.schedule_id.str();
  active_known_ = true;
  Emit(reject_, reject_.level(), active_, c.source_id, 0, now,
       first ? Fmt("active schedule '%s' (controller %u)", active_.c_str(), c.source_id)
             : Fmt("active schedule '%s' (was '%s', controller %u)", active_.c_str(),
                   previous.c_str(), c.source_id));
}

void GainsRule::OnAck(const bus::GainScheduleAck& a, std::int64_t now) {
  const std::string schedule = a.schedule_id.str();
  if (a.accepted) {
    const bool changed = reject_.Force(Level::kOk);
    Emit(reject_, changed ? reject_.previous() : reject_.level(), schedule, a.source_id,
         static_cast<double>(a.request_id), now,
         Fmt("schedule '%s' accepted by controller %u (request %llu); active: '%s'",
             schedule.c_str(), a.source_id, static_cast<unsigned long long>(a.request_id),
             a.active_schedule_id.c_str()));
  } else {
    reject_until_ns_ = now + config().gains.rejected_hold_ns;
    const bool changed = reject_.Force(Level::kWarn);
    Emit(reject_, changed ? reject_.previous() : reject_.level(), schedule, a.source_id,
         static_cast<double>(a.request_id), now,
         Fmt("schedule '%s' rejected by controller %u (request %llu): %s; still active: '%s'",
             schedule.c_str(), a.source_id, static_cast<unsigned long long>(a.request_id),
             a.reason.c_str(), a.active_schedule_id.c_str()));
  }
}

void GainsRule::Tick(std::int64_t now) {
  const auto& c = config();
  const Level clamp = now - clamped_last_ns_ < 2 * c.period_ns ? Level::kWarn : Level::kOk;
  if (speed_.Propose(clamp, now, c.gains.rejected_hold_ns)) {
    Emit(speed_, speed_.previous(), "speed-range", facts().controller_source, 0, now,
         Fmt("speed back inside the certified range of schedule '%s'", active_.c_str()));
  }
  if (reject_.level() == Level::kWarn && now >= reject_until_ns_ && reject_.Force(Level::kOk)) {
    Emit(reject_, reject_.previous(), active_, facts().controller_source, 0, now,
         Fmt("no rejected schedule for %.1f s; active: '%s'", Sec(c.gains.rejected_hold_ns),
             active_.c_str()));
  }
}

}  // namespace riderless::monitor
