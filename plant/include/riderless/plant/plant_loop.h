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

  /// `recorder` may be null. `duration` (s) ends the run after round(duration/period) periods.
  PlantLoop(Plant& plant, CommandSource& source, RunSummary& summary, Recorder* recorder,
            double duration);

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
  std::uint64_t periods_ = 0;
  bool in_rejected_burst_ = false;
};

}  // namespace riderless::plant
