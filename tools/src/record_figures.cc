#include "record_figures.h"

#include <cmath>
#include <stdexcept>

namespace riderless::tools {

const plant::RecordRow& RowAt(const plant::Record& record, double t) {
  if (record.rows.empty()) throw std::invalid_argument("the record has no rows");
  const plant::RecordRow* best = &record.rows.front();
  for (const auto& r : record.rows) {
    if (std::abs(r.t - t) < std::abs(best->t - t)) best = &r;
  }
  return *best;
}

Peak PeakRoll(const plant::Record& record) {
  Peak p;
  for (const auto& r : record.rows) {
    if (std::abs(r.phi) > std::abs(p.value)) p = {r.phi, r.t};
  }
  return p;
}

Peak PeakTorque(const plant::Record& record) {
  Peak p;
  for (const auto& r : record.rows) {
    if (std::abs(r.u_applied) > std::abs(p.value)) p = {r.u_applied, r.t};
  }
  return p;
}

std::optional<double> FirstRollAbove(const plant::Record& record, double level) {
  for (const auto& r : record.rows) {
    if (std::abs(r.phi) >= level) return r.t;
  }
  return std::nullopt;
}

std::optional<double> SettledBelow(const plant::Record& record, double level) {
  if (record.rows.empty() || std::abs(record.rows.back().phi) >= level) return std::nullopt;
  double since = record.rows.front().t;
  for (const auto& r : record.rows) {
    if (std::abs(r.phi) >= level) since = r.t;
  }
  return since;
}

}  // namespace riderless::tools
