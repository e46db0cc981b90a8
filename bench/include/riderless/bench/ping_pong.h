#pragma once

/// @file
/// The plain state/command ping-pong over the bus: the ping side runs an absolute-time
/// periodic loop (clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC), sends a State each
/// cycle and waits until the next cycle for the Command that answers it; the pong side
/// answers each State with a Command at once. Same topics, QoS and types as the real loop.

#include <atomic>
#include <cstdint>

#include "riderless/bench/measurement.h"
#include "riderless/bus/bus.h"

namespace riderless::bench {

struct PingOptions {
  int cycles = 1000;
  int warmup = 100;                  ///< cycles run first and not recorded
  std::int64_t period_ns = 10'000'000;
  std::int64_t budget_ns = 0;        ///< 0: one period
  std::uint32_t bicycle_id = 900;
  double discovery_timeout_s = 20;
};

/// Live counters for a progress line, written by the ping loop (relaxed atomics only).
struct Progress {
  std::atomic<int> done{0};
  std::atomic<int> total{0};
  std::atomic<std::uint64_t> misses{0};
  std::atomic<std::int64_t> last_latency_ns{-1};
  std::atomic<std::int64_t> max_latency_ns{0};
  std::atomic<bool> discovering{true};
};

/// Runs the ping side on `p`. Throws std::runtime_error when no pong answers within the
/// discovery timeout.
Measurement RunPing(bus::Participant& p, const PingOptions& o, Progress* progress);

/// Answers every State on `p` until SIGINT/SIGTERM, or `duration_s` (if > 0). Returns 0.
int RunPong(bus::Participant& p, double duration_s);

/// Sleeps until `t_ns` on CLOCK_MONOTONIC (absolute; returns at once if it has passed).
void SleepUntil(std::int64_t t_ns);

}  // namespace riderless::bench
