#include "rules/link.h"

#include "rules/format.h"

namespace riderless::monitor {

void LinkRule::OnState(const bus::State& s, Arrival arrival, std::int64_t now) {
  if (arrival == Arrival::kFirst || arrival == Arrival::kRestart) {
    errors_ = s.link_errors;  // a new plant counts from its own start
    errors_seen_ns_ = -1;
  }
  if (s.link_errors > errors_) errors_seen_ns_ = now;
  errors_ = s.link_errors;
  const bool recent = errors_seen_ns_ >= 0 && now - errors_seen_ns_ < 1'000'000'000;
  const Level desired = s.link_lost ? Level::kError : recent ? Level::kWarn : Level::kOk;
  if (!link_.Propose(desired, now, config().clear_hold_ns)) return;
  std::string msg;
  const auto total = static_cast<unsigned long long>(s.link_errors);
  if (link_.level() == Level::kError) {
    msg = Fmt("serial link to the board lost (sequence %llu): no measurement, the controller "
              "fails safe; %llu frames refused or lost so far",
              static_cast<unsigned long long>(s.sequence_number), total);
  } else if (link_.level() == Level::kWarn) {
    msg = Fmt("serial link up, but frames were refused or lost within the last 1.0 s (%llu so far)",
              total);
  } else {
    msg = Fmt("serial link to the board up, no frame refused or lost for 1.0 s (%llu so far)", total);
  }
  Emit(link_, link_.previous(), "plant", s.source_id, static_cast<double>(s.link_errors), now,
       std::move(msg));
}

}  // namespace riderless::monitor
