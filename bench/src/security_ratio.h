#pragma once

// riderless-bench --compare-plain: what DDS Security costs a pairing, from a plain and a
// secure ping-pong of it taken in turn (the same minutes of the machine), as ratios of
// their latency percentiles (issue 27).

#include <map>
#include <string>

#include "riderless/bench/measurement.h"

namespace riderless::bench {

using Env = std::map<std::string, std::string>;

/// What a plain run's spawned pong gets over this process's environment: RIDERLESS_SECURITY
/// and RIDERLESS_REQUIRE_SECURITY empty (CLI11 ignores an empty value), so that it is plain
/// whatever the shell exported: --compare-plain's secure runs may take their directory from
/// RIDERLESS_SECURITY, and the plain pong beside them must not.
Env PlainRunEnvironment();

/// Adds to `secure.extra`: "plain_latency_us" {p50, p99} (the plain run's), and
/// "security_ratio_p50" and "security_ratio_p99" (secure over plain; null when the plain
/// run has no figure).
void AddSecurityRatios(const Measurement& plain, Measurement* secure);

}  // namespace riderless::bench
