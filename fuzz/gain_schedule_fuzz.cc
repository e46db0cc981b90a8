// The gain schedule parser (files, watched files, pushes over the bus): any bytes are either
// a schedule or a std::invalid_argument; an accepted schedule also builds the real-time
// evaluator and answers a few speeds, as the controller would.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string_view>

#include "riderless/gains/gain_schedule.h"
#include "riderless/gains/gain_schedule_evaluator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const riderless::gains::GainSchedule s = riderless::gains::ParseGainSchedule(text, "fuzz");
    const riderless::gains::GainScheduleEvaluator k(s);
    std::array<double, riderless::gains::kMaxHeldInputs> held{};
    for (double v : {s.speeds.front(), 0.5 * (s.speeds.front() + s.speeds.back()), 1e3, std::numeric_limits<double>::quiet_NaN()}) {
      (void)k.Evaluate(v);
      (void)k.EvaluateOnGrid(-v);
      (void)k.EvaluateHeld(v, &held);  // a design for a delay's held gains (issue 26)
      (void)k.EvaluateHeldOnGrid(-v, &held);
    }
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
