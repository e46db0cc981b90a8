#include "run_phase.h"

#include <algorithm>
#include <cmath>

#include "riderless/stats/latency_histogram.h"

namespace riderless::bench {

nlohmann::json Phase(const plant::Record& record, const std::vector<plant::RecordedMiss>& missed,
                     std::int64_t begin, std::int64_t end,
                     const std::vector<process::Stall>& stalls) {
  const auto in_phase = [&](std::int64_t t) { return t >= begin && t < end; };
  stats::LatencyHistogram lat(100'000), to_ctl(100'000), cmp(100'000), to_plant(100'000);
  std::uint64_t periods = 0;
  const auto ns = [](double us) { return static_cast<std::int64_t>(std::max(0.0, us) * 1e3); };
  for (const plant::RecordRow& r : record.rows) {
    if (!in_phase(r.period_start_ns)) continue;
    ++periods;
    if (std::isnan(r.latency_us)) continue;
    lat.Record(ns(r.latency_us));
    to_ctl.Record(ns(r.to_controller_us));
    cmp.Record(ns(r.compute_us));
    to_plant.Record(ns(r.to_plant_us));
  }
  std::vector<process::MissedPeriod> misses;
  for (const auto& m : missed) {
    if (in_phase(m.start_ns)) misses.push_back({m.start_ns, ""});
  }
  const auto v = process::ExplainMisses(misses, stalls, kPeriodNs);
  auto us = [](const stats::LatencyHistogram& h) {
    return nlohmann::json{{"p50", h.PercentileUs(0.5)}, {"p99", h.PercentileUs(0.99)},
                          {"max", h.MaxUs()}};
  };
  return {{"seconds", static_cast<double>(end - begin) / 1e9},
          {"periods", periods},
          {"deadline_misses", misses.size()},
          {"misses_in_machine_stall", v.explained.size()},
          {"misses_machine_running", v.unexplained.size()},
          {"latency_us", us(lat)},
          {"to_controller_us", us(to_ctl)},
          {"compute_us", us(cmp)},
          {"to_plant_us", us(to_plant)}};
}

}  // namespace riderless::bench
