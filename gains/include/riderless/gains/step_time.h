#pragma once

/// @file
/// Where a design's time goes: each step's wall time and the process's CPU time over it.
/// On a shared machine the two differ by the time the design waited for a CPU, so both are
/// reported (`riderless-synth --json`).

#include <time.h>

#include <chrono>

namespace riderless::gains {

struct StepTime {
  double wall_s = 0.0;
  double cpu_s = 0.0;  ///< the whole process's CPU time (all threads) over the step

  StepTime& operator+=(const StepTime& o) {
    wall_s += o.wall_s;
    cpu_s += o.cpu_s;
    return *this;
  }
};

/// Starts at construction; Elapsed() is the time since.
class Stopwatch {
 public:
  Stopwatch() : wall_(std::chrono::steady_clock::now()), cpu_(ProcessCpu()) {}
  StepTime Elapsed() const {
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_).count(),
            ProcessCpu() - cpu_};
  }

 private:
  static double ProcessCpu() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e9;
  }
  std::chrono::steady_clock::time_point wall_;
  double cpu_;
};

}  // namespace riderless::gains
