#pragma once

// Reading what the services leave behind: the plant's CSV record and JSON summaries.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/plant/recorder.h"

namespace riderless::testing {

using plant::RecordRow;

/// The plant's --record file, read by the plant's own reader (either header).
inline std::vector<RecordRow> ReadRecord(const std::string& path) {
  return plant::ReadRecordFile(path).rows;
}

/// The row whose time is nearest `t`.
inline const RecordRow& At(const std::vector<RecordRow>& rows, double t) {
  if (rows.empty()) throw std::runtime_error("empty record");
  const RecordRow* best = &rows.front();
  for (const auto& r : rows) {
    if (std::abs(r.t - t) < std::abs(best->t - t)) best = &r;
  }
  return *best;
}

inline std::string TempFile(const std::string& tag, const std::string& ext) {
  const char* tmp = std::getenv("TMPDIR");
  std::string dir = tmp != nullptr ? tmp : "/tmp";
  static int n = 0;
  return dir + "/riderless-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++) + ext;
}

constexpr double kDeg = M_PI / 180.0;

/// What the monitor said (its --json event lines, in order) after the plants of `bicycles`
/// announced the ends of their runs: whether each did, and every liveness event worse than
/// OK after that — about an ended bicycle, or about the bus once all of them had ended. A
/// loaded machine may stall a run in the middle (a WARN there is news, not the end's fault);
/// after an orderly end there is nothing to report.
struct AfterTheEnd {
  std::vector<std::uint32_t> not_ended;
  std::vector<nlohmann::json> alarms;
};
inline AfterTheEnd EventsAfterTheEnd(const std::vector<nlohmann::json>& events,
                                     const std::vector<std::uint32_t>& bicycles) {
  AfterTheEnd out;
  std::vector<std::uint32_t> ended;
  auto has = [](const std::vector<std::uint32_t>& v, std::uint32_t id) {
    return std::find(v.begin(), v.end(), id) != v.end();
  };
  for (const auto& e : events) {
    if (!e.is_object() || !e.contains("rule")) continue;
    const auto id = e.value("bicycle_id", 0u);
    if (e["rule"] == "liveness" && e["level"] == "OK" &&
        e.value("message", "").find("ended its run") != std::string::npos && !has(ended, id)) {
      ended.push_back(id);
      continue;
    }
    const bool after = id == 0 ? ended.size() == bicycles.size() : has(ended, id);
    if (after && e["rule"] == "liveness" && e["level"] != "OK") out.alarms.push_back(e);
  }
  for (const auto id : bicycles) {
    if (!has(ended, id)) out.not_ended.push_back(id);
  }
  return out;
}

}  // namespace riderless::testing
