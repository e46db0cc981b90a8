#pragma once

/// @file
/// What a real-time loop asks of the operating system, and a plain account of what it got:
/// locked memory (no page faults mid-period), SCHED_FIFO, a pinned CPU.

#include <string>

#include <nlohmann/json.hpp>

namespace CLI {
class App;
}

namespace riderless::process {

struct RealtimeRequest {
  bool enabled = false;  ///< ask at all (--rt)
  int priority = 80;     ///< SCHED_FIFO priority, 1..99
  int cpu = -1;          ///< pin the calling thread to this CPU; -1: leave it
};

/// Applies `request` to the calling thread (and locks the process's memory). Never fails:
/// what is not permitted is logged as a warning and reported as null in the result,
/// {"requested": bool, "cpus_allowed": [the CPUs the process was started on], "memory_locked":
/// bool, "sched_fifo_priority": n|null, "cpu": n|null}.
nlohmann::json EnterRealtime(const RealtimeRequest& request);

/// With `request.enabled`: gives every other thread of the process that exists now — the
/// middleware's receive and event threads, created with the participant — SCHED_FIFO at
/// `request.priority - 5`, so that under CPU load the samples the loop waits for are not
/// stuck behind ordinary work. Call it after creating the participant and before starting
/// threads that must stay ordinary. Returns how many threads were raised (-1 if refused).
int RaiseMiddlewareThreads(const RealtimeRequest& request);

/// Adds --rt, --rt-priority and --cpu to `app`, filling `request`; `what` names the loop.
void AddRealtimeOptions(CLI::App& app, RealtimeRequest& request, const std::string& what);

}  // namespace riderless::process
