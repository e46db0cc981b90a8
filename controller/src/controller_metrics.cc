// riderless-controller's /metrics (--http): the loop's own atomic counters, read at each
// scrape, plus its compute-time histogram, which the loop observes into lock-free.

#include <spdlog/spdlog.h>

#include <tuple>
#include <vector>

#include "controller_node.h"
#include "riderless/live/process_metrics.h"

namespace riderless::controller {

void ControllerNode::StartHttp() {
  registry_ = std::make_unique<live::Registry>();
  live::Registry& r = *registry_;
  live::AddProcessMetrics(r);
  const live::Labels l = {{"bicycle_id", std::to_string(options_.bicycle_id)}};
  const ControllerLoopStats& st = loop_->stats();
  struct Mirror {
    live::Counter* counter;
    const std::atomic<std::uint64_t>* total;
  };
  const std::vector<std::tuple<const char*, const char*, const std::atomic<std::uint64_t>*>> totals = {
      {"riderless_controller_states_total", "States taken for this bicycle.", &st.states},
      {"riderless_controller_commands_total", "Commands sent (not counting failsafe ones).",
       &st.commands},
      {"riderless_controller_commands_dropped_total",
       "Answers or failsafe commands the bus did not send.", &st.commands_dropped},
      {"riderless_controller_saturated_commands_total",
       "Commands whose K(v)x exceeded the actuator limit.", &st.saturated},
      {"riderless_controller_speed_clamped_commands_total",
       "Commands for a speed outside the schedule's certified range.", &st.speed_clamped},
      {"riderless_controller_invalid_states_total", "States skipped as non-finite or impossible.",
       &st.invalid_states},
      {"riderless_controller_foreign_states_total", "Another bicycle's states, skipped.",
       &st.foreign_states},
      {"riderless_controller_failsafe_entries_total", "Times the loop entered failsafe.",
       &st.failsafe_entries},
      {"riderless_controller_failsafe_commands_total", "Zero-torque failsafe commands sent.",
       &st.failsafe_commands},
      {"riderless_controller_swaps_applied_total", "Schedule swaps the loop applied.",
       &st.swaps_applied},
      {"riderless_controller_plant_runs_ended_total", "Plant runs that ended in order.",
       &st.runs_ended},
  };
  std::vector<Mirror> mirrors;
  for (const auto& [name, help, total] : totals) {
    mirrors.push_back({&r.AddCounter(name, help, l), total});
  }
  live::Counter& accepted =
      r.AddCounter("riderless_controller_schedules_accepted_total", "Schedules accepted.", l);
  live::Counter& rejected = r.AddCounter("riderless_controller_schedules_rejected_total",
                                         "Schedules rejected (the running one stayed).", l);
  live::Gauge& failsafe = r.AddGauge("riderless_controller_in_failsafe",
                                     "1 while commanding zero torque for want of a valid state.", l);
  live::Gauge& strength = r.AddGauge(
      "riderless_controller_ownership_strength",
      "OWNERSHIP_STRENGTH of this controller's commands (primary 100, standby 50 by default).", l);
  strength.Set(options_.ownership_strength);
  live::Info& schedule = r.AddInfo("riderless_schedule_info", "The gain schedule in force.", l,
                                   "schedule_id");
  loop_outputs_->ObserveComputeInto(&r.AddHistogram(
      "riderless_controller_compute_seconds",
      "State taken to command written, on the controller's clock.",
      live::LatencyBucketsSeconds(), l));
  r.AddRefresh([this, mirrors, &st, &accepted, &rejected, &failsafe, &schedule] {
    for (const auto& m : mirrors) m.counter->Set(static_cast<double>(m.total->load()));
    failsafe.Set(st.in_failsafe.load() ? 1 : 0);
    std::lock_guard lock(loader_mutex_);  // the loader's, never the loop's
    accepted.Set(static_cast<double>(accepted_));
    rejected.Set(static_cast<double>(rejected_));
    schedule.Set(active_id_);
  });
  http_ = std::make_unique<live::HttpServer>();
  http_->Metrics(r);
  http_->Start(live::ParseListenAddress(options_.http));
  spdlog::info("/metrics on http://{}", options_.http);
}

}  // namespace riderless::controller
