#include "riderless/bench/measurement.h"

#include <cmath>
#include <cstdlib>

namespace riderless::bench {

void AppendRound(Measurement* pooled, Measurement round) {
  if (round.cycles.empty()) return;
  round.cycles.front().starts_round = !pooled->cycles.empty();
  pooled->cycles.insert(pooled->cycles.end(), round.cycles.begin(), round.cycles.end());
  pooled->duplicates += round.duplicates;
  pooled->writes_dropped += round.writes_dropped;
}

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
    if (!std::isnan(c.state_out_us)) f.state_out_us.Add(c.state_out_us);
    if (!std::isnan(c.to_controller_us)) f.to_controller_us.Add(c.to_controller_us);
    if (!std::isnan(c.compute_us)) f.compute_us.Add(c.compute_us);
    if (!std::isnan(c.to_plant_us)) f.to_plant_us.Add(c.to_plant_us);
    if (m.jitter_measured) f.jitter_us.Add(static_cast<double>(c.woke_ns - c.scheduled_ns) / 1e3);
    if (m.jitter_measured && i > 0 && !c.starts_round && !m.cycles[i - 1].skipped) {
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
  state_out_us.Append(o.state_out_us);
  to_controller_us.Append(o.to_controller_us);
  compute_us.Append(o.compute_us);
  to_plant_us.Append(o.to_plant_us);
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
  if (!state_out_us.empty() || !to_controller_us.empty()) {
    j["legs_us"] = {{"state_out", state_out_us.ToJson()},
                    {"to_controller", to_controller_us.ToJson()},
                    {"compute", compute_us.ToJson()},
                    {"to_plant", to_plant_us.ToJson()}};
  }
  if (histograms) {
    j["histograms"] = {{"latency_us", latency_us.MakeHistogram().ToJson()},
                       {"jitter_us", jitter_us.MakeHistogram(0.1, 1e6).ToJson()}};
  }
  return j;
}

}  // namespace riderless::bench
