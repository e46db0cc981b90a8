#pragma once

/// @file
/// The whole loop as users run it: the real `riderless-plant` (the paper-controlled scenario)
/// against the real `riderless-controller` (the shipped schedule, the real control law), on
/// one domain, with the plant's record (`--record-legs`) read back into the bench's cycles:
/// per period the latency from the state's sample time to its command's arrival and its legs
/// (state out, to controller, compute, to plant), all on the plant's clock (the controller's
/// compute time is a duration on its own). Lockstep runs as fast as the loop goes (each
/// period waits for its command); real time runs the 10 ms period.
///
/// A period whose command came late or not at all (as the plant counts them) is a lost
/// cycle, a period the plant skipped after an overrun a skipped one; the plant's wake-up
/// jitter is its own summary's (`extra.plant_period_jitter_us`), since the record holds the
/// period's scheduled start only.

#include <cstdint>
#include <string>

#include "riderless/bench/measurement.h"
#include "riderless/bus/options.h"

namespace riderless::bench {

struct LoopOptions {
  std::string bin_dir;         ///< where riderless-plant and riderless-controller are
  bus::BusOptions bus;         ///< domain and network (the middleware comes per run)
  bool lockstep = false;       ///< false: real time at 10 ms
  int cycles = 1000;           ///< measured periods
  int warmup = 100;            ///< periods run first and not measured
  bool rt = false;             ///< plant and controller ask for SCHED_FIFO (--rt)
  std::string work_dir = "/tmp";
  double timeout_s = 120;      ///< beyond the run's own length
};

/// Runs one loop: the controller on `controller`, the plant on `plant` ("cyclonedds" or
/// "fastdds"). Throws std::runtime_error when a service fails (with its output).
Measurement RunLoop(const LoopOptions& o, bus::Middleware plant, bus::Middleware controller);

}  // namespace riderless::bench
