#include "rules/roll.h"

#include <cmath>

#include "rules/format.h"

namespace riderless::monitor {

void RollRule::OnState(const bus::State& s, Arrival arrival, std::int64_t now) {
  if (arrival == Arrival::kFirst || arrival == Arrival::kRestart) facts().fallen = false;
  // A gateway that lost its board has no roll to judge (NaN): the link rule says so.
  if (s.link_lost) return;
  const auto& r = config().roll;
  const double a = std::abs(s.phi);
  const bool newly_fallen = !facts().fallen && a >= r.fallen_rad;
  if (newly_fallen) facts().fallen = true;
  Level desired = a >= r.error_rad ? Level::kError : a >= r.warn_rad ? Level::kWarn : Level::kOk;
  // Hysteresis in value: a level holds while |φ| stays within the band under its threshold.
  const Level current = roll_.level();
  if (desired < current) {
    const double thr = current == Level::kError ? r.error_rad : r.warn_rad;
    if (a > thr - r.hysteresis_rad) desired = current;
  }
  const bool broken = !std::isfinite(s.phi);
  if (facts().fallen || broken) desired = Level::kError;
  const bool changed = roll_.Propose(desired, now, config().clear_hold_ns);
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
  Emit(roll_, changed ? roll_.previous() : roll_.level(), "plant", s.source_id, s.phi, now,
       std::move(msg));
}

}  // namespace riderless::monitor
