#pragma once

/// @file
/// What a measurement run records and what it makes of it. A run is a periodic loop on one
/// process (the pinging side, standing in for the plant): each cycle it wakes at an absolute
/// time, sends a state and waits for the command that answers it. Every time here is that
/// one process's CLOCK_MONOTONIC, so the hosts need no clock sync. The ping-pong mode fills
/// it today; a full-loop mode (the real plant and controller) can fill the same records and
/// reuse the analysis and the report.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/bench/distribution.h"

namespace riderless::bench {

/// One period of the loop, all on the measuring process's clock, ns.
struct Cycle {
  std::int64_t scheduled_ns = 0;   ///< the ideal wake-up: start + k·period
  std::int64_t woke_ns = 0;        ///< when the loop actually woke
  std::int64_t sent_ns = 0;        ///< the state's sample time (written right after)
  std::int64_t answered_ns = -1;   ///< the answering command's arrival; -1: none arrived
  /// The loop was already a whole period late for this cycle (after a stall): it was skipped
  /// rather than sent in a burst, as cyclictest and a real-time loop do; a deadline miss.
  bool skipped = false;
  /// The first cycle of a later round (riderless-bench --rounds): the loop stopped before
  /// it, so its wake-up is no interval from the cycle before.
  bool starts_round = false;
  /// Where the latency went (the full loop's record has them; NaN when not known): the
  /// state's write, to the controller, its computation, back to the plant, µs.
  double state_out_us = kNoLeg, to_controller_us = kNoLeg, compute_us = kNoLeg,
         to_plant_us = kNoLeg;
  static constexpr double kNoLeg = std::numeric_limits<double>::quiet_NaN();
};

struct Measurement {
  /// "ping-pong" (bench ping against bench pong), "loop-lockstep" or "loop-realtime" (the
  /// real riderless-plant and riderless-controller, loop_bench.h).
  std::string kind = "ping-pong";
  std::string pairing;          ///< "<ping vendor>:<pong vendor>"
  std::string ping_middleware;  ///< the measuring side
  std::string pong_middleware;  ///< the answering side
  std::int64_t period_ns = 0;
  std::int64_t budget_ns = 0;   ///< an answer later than this after its state is a miss
  double discovery_s = 0;       ///< until the first answer came back
  std::vector<Cycle> cycles;
  std::uint64_t duplicates = 0; ///< answers for a state already answered (ignored)
  std::uint64_t writes_dropped = 0;  ///< states the middleware refused to send (probes too)
  /// Of the deadline misses, those in a period where one CPU stood still long enough to
  /// cause them (the stall witness, riderless/process/stall_witness.h); -1: no witness ran.
  std::int64_t misses_in_machine_stall = -1;
  /// False when the measuring side's wake-up times are not in the cycles (the full loop:
  /// the plant reports its own period jitter, in `extra`); jitter is then left out.
  bool jitter_measured = true;
  /// What else the run reports about itself (the loop: the plant's period jitter, its
  /// summary), copied into the run's JSON.
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
};

/// Adds a later round of the same pairing to `pooled` (riderless-bench --rounds): its cycles
/// after pooled's, its counters added, the first round's discovery time kept.
void AppendRound(Measurement* pooled, Measurement round);

/// The cycles that missed their deadline (late, lost or skipped), as the periods they began.
std::vector<std::int64_t> MissedPeriodStarts(const Measurement& m);

/// The figures of one run (or of several pooled).
struct Figures {
  std::int64_t period_ns = 0;
  std::int64_t budget_ns = 0;
  std::uint64_t cycles = 0;
  Distribution latency_us;         ///< state sent → its command arrived
  Distribution jitter_us;          ///< wake-up − scheduled (period error of the abs-time loop)
  Distribution interval_error_us;  ///< |wake-to-wake interval − period|
  std::uint64_t deadline_misses = 0;  ///< late + lost + skipped
  std::uint64_t late = 0;     ///< answered later than the budget
  std::uint64_t lost = 0;     ///< sent, never answered
  std::uint64_t skipped = 0;  ///< not sent: the loop overran the whole period
  std::int64_t misses_in_machine_stall = -1;  ///< see Measurement; -1: no witness ran
  /// The latency's legs (cycles that have them): state out, to controller, compute, to plant.
  Distribution state_out_us, to_controller_us, compute_us, to_plant_us;

  static Figures Of(const Measurement& m);
  void Append(const Figures& other);

  /// {"cycles", "period_ms", "budget_ms", "deadline_misses", "late", "lost", "skipped",
  ///  "latency_us": {p50, p90, p99, p99_9, max, ...}, "jitter_us": {...},
  ///  "interval_error_us": {...}}, "legs_us": {state_out, to_controller, compute, to_plant}
  ///  when the cycles have them, with a stall witness "misses_in_machine_stall" and
  ///  "misses_machine_running", and with histograms "histograms": {"latency_us": ...}.
  nlohmann::ordered_json ToJson(bool histograms) const;
};

}  // namespace riderless::bench
