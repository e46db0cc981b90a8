#pragma once

/// @file
/// What the monitor prints: one human line or one JSON object per event, and the summary
/// object that ends a run (the last line of stdout, read by `riderless run --json`).

#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "riderless/monitor/engine.h"

namespace riderless::monitor {

/// {"t": seconds since `start_ns`, "rule", "level", "source", "value", "message",
///  "previous", "bicycle_id", "source_id"}; "source" is the event's subject.
nlohmann::ordered_json EventJson(const Event& e, std::int64_t start_ns);

/// "  12.345 s  ERROR  roll        bicycle 1 plant (source 42): |phi| = ... [was WARN]"
std::string HumanLine(const Event& e, std::int64_t start_ns);

/// {"worst_level", "counts": {"<rule>": {"<level>": n}} with every rule and level,
///  "samples": {"state", "command", "gains_ack", "ignored"}, "saturated_commands",
///  "deadline_misses", "bicycles", "duration_s", "exit_code"}.
nlohmann::ordered_json SummaryJson(const Summary& s, double duration_s);

/// The exit status a supervisor reads (monitor/README.md): 0 when the worst level of the
/// run was OK or WARN, 1 for ERROR, 3 for STALE. (2 is a usage error, 4 the monitor itself
/// failed.)
int ExitCode(Level worst);

}  // namespace riderless::monitor
