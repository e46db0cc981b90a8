#pragma once

// riderless-bench --compare-plain: what DDS Security costs a pairing, from a plain and a
// secure ping-pong of it taken in turn (the same minutes of the machine), as ratios of
// their latency percentiles (issue 27).

#include "riderless/bench/measurement.h"

namespace riderless::bench {

/// Adds to `secure.extra`: "plain_latency_us" {p50, p99} (the plain run's), and
/// "security_ratio_p50" and "security_ratio_p99" (secure over plain; null when the plain
/// run has no figure).
void AddSecurityRatios(const Measurement& plain, Measurement* secure);

}  // namespace riderless::bench
