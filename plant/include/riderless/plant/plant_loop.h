#pragma once

/// @file
/// One period of the plant service, the same in every mode (offline in-process now; real-time
/// and lockstep over DDS later): read the state → get the command → write it → advance →
/// record and summarise. What paces the periods (nothing, clock_nanosleep, the command's
/// arrival) is the caller's business; Tick() itself is **real-time safe**.

#include <cstdint>

#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_interface.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/run_summary.h"

namespace riderless::plant {

class PlantLoop {
 public:
  /// What the caller may want to log (outside the real-time path, or deferred).
  struct TickResult {
    bool ran = false;                     ///< false: the run is over (fallen or duration reached)
    bool rejected_burst_started = false;  ///< the first rejected command after valid ones
    CommandSample command;                ///< as received
  };

  /// Whether the plant feels a fresh command's latency: it acts from its arrival, latency_us
  /// after the period's start (Plant::write_at), the previous torque holding until then. Real
  /// time and offline: felt (in-process sources report 0, so nothing changes for them).
  /// Lockstep: ignored, since its latency is wall-clock time while simulated time waits for
  /// the command (a link model would supply a simulated one).
  enum class Latency { kFelt, kIgnored };

  /// `recorder` may be null. `duration` (s) ends the run after round(duration/period) periods.
  PlantLoop(Plant& plant, CommandSource& source, RunSummary& summary, Recorder* recorder,
            double duration, Latency latency = Latency::kFelt);

  /// Runs one period unless the run is over.
  TickResult Tick();

  /// Ticks until the run is over. Returns the number of periods run.
  std::uint64_t RunToEnd();

  /// Completes the summary from the plant's final state (and the recorder's dropped rows).
  /// Does not stop the recorder.
  void Finish();

  bool done() const;

 private:
  Plant& plant_;
  CommandSource& source_;
  RunSummary& summary_;
  Recorder* recorder_;
  std::uint64_t max_periods_;
  Latency latency_;
  std::uint64_t periods_ = 0;
  bool in_rejected_burst_ = false;
};

}  // namespace riderless::plant
