#include "riderless/process/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <dirent.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>

#include <cerrno>
#include <cstring>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "riderless/process/cpu_placement.h"

namespace riderless::process {

nlohmann::json EnterRealtime(const RealtimeRequest& r) {
  // Where the process was started (a fleet's placement: process/cpu_placement.h), read before
  // --cpu narrows this thread.
  nlohmann::json rt = {{"requested", r.enabled}, {"cpus_allowed", AllowedCpus()}};
  if (!r.enabled) return rt;
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    rt["memory_locked"] = true;
  } else {
    rt["memory_locked"] = false;
    spdlog::warn("--rt: memory not locked ({}); page faults may delay periods",
                 std::strerror(errno));
  }
  sched_param sp{};
  sp.sched_priority = r.priority;
  if (const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); rc == 0) {
    rt["sched_fifo_priority"] = r.priority;
  } else {
    rt["sched_fifo_priority"] = nullptr;
    spdlog::warn("--rt: SCHED_FIFO not permitted ({}); running with the normal scheduler "
                 "(needs root, CAP_SYS_NICE or an rtprio limit)",
                 std::strerror(rc));
  }
  if (r.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(r.cpu, &set);
    const bool pinned = pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
    rt["cpu"] = pinned ? nlohmann::json(r.cpu) : nlohmann::json(nullptr);
    if (!pinned) spdlog::warn("--rt: could not pin to CPU {}", r.cpu);
  }
  return rt;
}

int RaiseMiddlewareThreads(const RealtimeRequest& r) {
  if (!r.enabled) return 0;
  const pid_t self = static_cast<pid_t>(gettid());
  sched_param sp{};
  sp.sched_priority = std::max(1, r.priority - 5);
  int raised = 0;
  DIR* dir = opendir("/proc/self/task");
  if (dir == nullptr) return -1;
  while (dirent* e = readdir(dir)) {
    const pid_t tid = static_cast<pid_t>(std::atoi(e->d_name));
    if (tid <= 0 || tid == self) continue;
    if (sched_setscheduler(tid, SCHED_FIFO, &sp) == 0) {
      ++raised;
    } else {
      raised = -1;
      break;
    }
  }
  closedir(dir);
  if (raised < 0) {
    spdlog::warn("--rt: the middleware's threads keep the normal scheduler (not permitted)");
  }
  return raised;
}

void AddRealtimeOptions(CLI::App& app, RealtimeRequest& r, const std::string& what) {
  app.add_flag("--rt", r.enabled,
               what + " asks for SCHED_FIFO and locked memory (says so when not permitted)");
  app.add_option("--rt-priority", r.priority, "with --rt: SCHED_FIFO priority")
      ->check(CLI::Range(1, 99))
      ->capture_default_str();
  app.add_option("--cpu", r.cpu, "with --rt: pin " + what + " to this CPU");
}

}  // namespace riderless::process
