#pragma once

// riderless-bench --fleet N1,N2,...: the fleet bench (issue 28) under the name the issue gave
// it. The fleet's run has nothing of the ping-pong's options, so riderless-bench hands the
// whole command line to riderless-bench-fleet, with --fleet read as its --bicycles.

namespace riderless::bench {

/// If `argv` has --fleet (or --fleet=LIST), replaces this process by riderless-bench-fleet
/// with the same arguments, --fleet renamed --bicycles; returns only when it has none, or
/// when the exec failed (then with the error said on stderr and 1 to exit with).
int ExecFleetBenchIfAsked(int argc, char** argv);

}  // namespace riderless::bench
