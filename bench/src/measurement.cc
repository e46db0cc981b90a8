#include "riderless/bench/measurement.h"

#include <cstdlib>

namespace riderless::bench {

Figures Figures::Of(const Measurement& m) {
  Figures f;
  f.period_ns = m.period_ns;
  f.budget_ns = m.budget_ns;
  f.cycles = m.cycles.size();
  f.latency_us.Reserve(m.cycles.size());
  f.jitter_us.Reserve(m.cycles.size());
  for (std::size_t i = 0; i < m.cycles.size(); ++i) {
    const Cycle& c = m.cycles[i];
    if (c.skipped) {
      ++f.skipped;
      continue;
    }
    f.jitter_us.Add(static_cast<double>(c.woke_ns - c.scheduled_ns) / 1e3);
    if (i > 0 && !m.cycles[i - 1].skipped) {
      const std::int64_t interval = c.woke_ns - m.cycles[i - 1].woke_ns;
      f.interval_error_us.Add(static_cast<double>(std::llabs(interval - m.period_ns)) / 1e3);
    }
    if (c.answered_ns < 0) {
      ++f.lost;
      continue;
    }
    const std::int64_t latency = c.answered_ns - c.sent_ns;
    f.latency_us.Add(static_cast<double>(latency) / 1e3);
    if (latency > m.budget_ns) ++f.late;
  }
  f.deadline_misses = f.late + f.lost + f.skipped;
  f.misses_in_machine_stall = m.misses_in_machine_stall;
  return f;
}

std::vector<std::int64_t> MissedPeriodStarts(const Measurement& m) {
  std::vector<std::int64_t> out;
  for (const Cycle& c : m.cycles) {
    if (c.skipped || c.answered_ns < 0 || c.answered_ns - c.sent_ns > m.budget_ns) {
      out.push_back(c.scheduled_ns);
    }
  }
  return out;
}

void Figures::Append(const Figures& o) {
  const bool first = period_ns == 0 && cycles == 0;
  if (period_ns == 0) {
    period_ns = o.period_ns;
    budget_ns = o.budget_ns;
  }
  cycles += o.cycles;
  latency_us.Append(o.latency_us);
  jitter_us.Append(o.jitter_us);
  interval_error_us.Append(o.interval_error_us);
  deadline_misses += o.deadline_misses;
  late += o.late;
  lost += o.lost;
  skipped += o.skipped;
  // Pooled only if every run had a witness.
  if (first) {
    misses_in_machine_stall = o.misses_in_machine_stall;
  } else if (misses_in_machine_stall < 0 || o.misses_in_machine_stall < 0) {
    misses_in_machine_stall = -1;
  } else {
    misses_in_machine_stall += o.misses_in_machine_stall;
  }
}

nlohmann::ordered_json Figures::ToJson(bool histograms) const {
  nlohmann::ordered_json j;
  j["cycles"] = cycles;
  j["period_ms"] = static_cast<double>(period_ns) / 1e6;
  j["budget_ms"] = static_cast<double>(budget_ns) / 1e6;
  j["deadline_misses"] = deadline_misses;
  j["late"] = late;
  j["lost"] = lost;
  j["skipped"] = skipped;
  if (misses_in_machine_stall >= 0) {
    j["misses_in_machine_stall"] = misses_in_machine_stall;
    j["misses_machine_running"] =
        static_cast<std::int64_t>(deadline_misses) - misses_in_machine_stall;
  }
  j["latency_us"] = latency_us.ToJson();
  j["jitter_us"] = jitter_us.ToJson();
  j["interval_error_us"] = interval_error_us.ToJson();
  if (histograms) {
    j["histograms"] = {{"latency_us", latency_us.MakeHistogram().ToJson()},
                       {"jitter_us", jitter_us.MakeHistogram(0.1, 1e6).ToJson()}};
  }
  return j;
}

}  // namespace riderless::bench
