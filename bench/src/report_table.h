#pragma once
// The human table of a riderless-bench report, on stderr (the JSON goes to stdout).

#include <nlohmann/json.hpp>

namespace riderless::bench {

/// One row per run (latency, jitter, misses, ratios to the baselines), the latency's legs of
/// the whole-loop runs, and the baselines measured in the same run.
void PrintReportTable(const nlohmann::ordered_json& report);

}  // namespace riderless::bench
