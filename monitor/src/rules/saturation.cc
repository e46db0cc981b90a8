#include "rules/saturation.h"

#include <algorithm>

#include "rules/format.h"

namespace riderless::monitor {

void SaturationRule::OnCommand(const bus::Command& c, std::int64_t now) {
  // The window measures time at the limit, one command per period. The plant's handshake
  // publishes state 0 for half a second and every answer to it answers the same period: a
  // bicycle released at a large roll would otherwise start its run at ERROR from fifty
  // saturated answers to one state.
  const bool repeat = answered_any_ && c.state_sequence_number == last_answered_;
  answered_any_ = true;
  last_answered_ = c.state_sequence_number;
  if (repeat) return;
  window_.Add(now, c.saturated ? 1 : 0, 1);
  if (c.saturated) {
    ++totals().saturated_commands;
    last_saturated_torque_ = c.torque_unsaturated;
  }
  Propose(now);
}

void SaturationRule::Tick(std::int64_t now) {
  // The window expires even when no command arrives.
  window_.Advance(now);
  Propose(now);
}

void SaturationRule::Propose(std::int64_t now) {
  const auto& s = config().saturation;
  // Fraction of the window's time at the limit: saturated commands over the commands a
  // full window holds (so the very first command, saturated, is 1 %, not 100 %).
  const auto expected = static_cast<std::uint64_t>(s.window_ns / config().period_ns);
  const double f = static_cast<double>(window_.hits()) /
                   static_cast<double>(std::max<std::uint64_t>({window_.total(), expected, 1}));
  const Level desired = f >= s.error_fraction ? Level::kError
                        : (f >= s.warn_fraction || (s.warn_on_any && window_.hits() > 0))
                            ? Level::kWarn
                            : Level::kOk;
  if (!saturation_.Propose(desired, now, config().clear_hold_ns)) return;
  Emit(saturation_, saturation_.previous(), "controller", facts().controller_source, f, now,
       Fmt("%llu of %llu commands at the actuator limit in the last %.1f s (%.0f%%; warn %s, "
           "error %.0f%%); last saturated request %.3f N·m",
           static_cast<unsigned long long>(window_.hits()),
           static_cast<unsigned long long>(window_.total()), Sec(s.window_ns), 100 * f,
           s.warn_on_any ? "any" : Fmt("%.0f%%", 100 * s.warn_fraction).c_str(),
           100 * s.error_fraction, last_saturated_torque_));
}

}  // namespace riderless::monitor
