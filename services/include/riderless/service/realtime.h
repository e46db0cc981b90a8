#pragma once

/// @file
/// What a real-time loop asks of the operating system, and a plain account of what it got:
/// locked memory (no page faults mid-period), SCHED_FIFO, a pinned CPU.

#include <nlohmann/json.hpp>

namespace riderless::service {

struct RealtimeRequest {
  bool enabled = false;  ///< ask at all (--rt)
  int priority = 80;     ///< SCHED_FIFO priority, 1..99
  int cpu = -1;          ///< pin the calling thread to this CPU; -1: leave it
};

/// Applies `request` to the calling thread (and locks the process's memory). Never fails:
/// what is not permitted is logged as a warning and reported as null in the result,
/// {"requested": bool, "memory_locked": bool, "sched_fifo_priority": n|null, "cpu": n|null}.
nlohmann::json EnterRealtime(const RealtimeRequest& request);

}  // namespace riderless::service
