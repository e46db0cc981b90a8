#pragma once

// Reading what the services leave behind: the plant's CSV record and JSON summaries.

#include <cmath>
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
};

/// The plant's --record file (header as plant/README.md gives it).
inline std::vector<RecordRow> ReadRecord(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line) ||
      line != "t,phi,delta,phi_dot,delta_dot,v,u_cmd,u_applied,T_phi,latency_us,"
              "state_out_us,to_controller_us,compute_us,to_plant_us,period_start_ns") {
    throw std::runtime_error(path + ": not a plant record (header: " + line + ")");
  }
  std::vector<RecordRow> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    double v[14];
    for (double& x : v) {
      std::getline(ss, cell, ',');
      x = cell == "nan" || cell.empty() ? NAN : std::stod(cell);
    }
    std::getline(ss, cell, ',');
    rows.push_back({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11],
                    v[12], v[13], cell.empty() ? 0 : std::stoll(cell)});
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

}  // namespace riderless::testing
