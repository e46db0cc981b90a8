#pragma once

// One phase of a bench run on the real services (a quiet baseline, then the phase under test),
// judged from the plant's record: the periods whose command was late or missing and how many
// of those fell in a machine stall (the stall witness), the command latency and its legs.
// Shared by riderless-bench-swaps and riderless-bench-live.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/plant/recorder.h"
#include "riderless/process/stall_witness.h"

namespace riderless::bench {

inline constexpr std::int64_t kPeriodNs = 10'000'000;

/// The periods that started in [begin, end): misses (plant::MissedPeriods: late or missing
/// commands, periods skipped after an overrun) and how many fell in a machine stall, the
/// latency and its legs.
nlohmann::json Phase(const plant::Record& record, const std::vector<plant::RecordedMiss>& missed,
                     std::int64_t begin, std::int64_t end,
                     const std::vector<process::Stall>& stalls);

}  // namespace riderless::bench
