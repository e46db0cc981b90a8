#pragma once

// Reading what the services leave behind: the plant's CSV record and JSON summaries.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace riderless::testing {

struct RecordRow {
  double t, phi, delta, phi_dot, delta_dot, v, u_cmd, u_applied, t_phi, latency_us;
  double state_out_us, to_controller_us, compute_us, to_plant_us;
  std::int64_t period_start_ns;
  std::string command;  ///< fresh | late | missing ("" without --record-legs)
};

/// The plant's --record file (header as plant/README.md gives it): the standard ten columns,
/// or with --record-legs fifteen (the legs are NaN and period_start_ns 0 without).
inline std::vector<RecordRow> ReadRecord(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  const std::string standard = "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us";
  const std::string legs = standard + ",state_out_us,to_controller_us,compute_us,to_plant_us,"
                                      "period_start_ns,command";
  if (!std::getline(in, line) || (line != standard && line != legs)) {
    throw std::runtime_error(path + ": not a plant record (header: " + line + ")");
  }
  const bool with_legs = line == legs;
  std::vector<RecordRow> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    double v[14];
    for (int i = 0; i < 14; ++i) {
      if (i >= 10 && !with_legs) {
        v[i] = NAN;
        continue;
      }
      std::getline(ss, cell, ',');
      v[i] = cell == "nan" || cell.empty() ? NAN : std::stod(cell);
    }
    std::int64_t start = 0;
    std::string command;
    if (with_legs && std::getline(ss, cell, ',') && !cell.empty()) start = std::stoll(cell);
    if (with_legs) std::getline(ss, command, ',');
    rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11],
                    v[12], v[13], start, command});
  }
  return rows;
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
