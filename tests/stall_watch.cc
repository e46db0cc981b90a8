// stall_watch: the stall witness as a process of its own, for deploy/test.sh's real-time pass.
// It runs beside one real-time test at a time; when the test fails, what it saw decides
// whether the machine explains the failure (a CPU stood still for half a period or more:
// the test may be rerun once, and the log says so) or not (the failure fails the run).
//
//   stall_watch    runs until SIGINT or SIGTERM, then prints one JSON line:
//                  {"longest_ms", "half_period_stalls", "stalls", "realtime"}

#include <time.h>

#include <algorithm>
#include <cstdint>
#include <iostream>

#include <nlohmann/json.hpp>

#include "riderless/process/shutdown.h"
#include "riderless/process/stall_witness.h"

int main() {
  riderless::process::InstallShutdownHandlers();
  riderless::process::StallWitness witness;
  while (!riderless::process::ShutdownRequested()) {
    const timespec tick{0, 20'000'000};
    nanosleep(&tick, nullptr);  // not synchronisation: how often it looks for the signal
  }
  const auto stalls = witness.Stop();
  std::int64_t longest = 0;
  int half_period = 0;
  for (const auto& s : stalls) {
    longest = std::max(longest, s.length_ns());
    half_period += s.length_ns() >= 5'000'000;
  }
  std::cout << nlohmann::json{{"longest_ms", static_cast<double>(longest) / 1e6},
                              {"half_period_stalls", half_period},
                              {"stalls", stalls.size()},
                              {"realtime", witness.realtime()}}
                   .dump()
            << std::endl;
  return 0;
}
