#include "plant_metrics.h"

#include "riderless/live/process_metrics.h"

namespace riderless::plant {

namespace {
live::Labels Bicycle(std::uint32_t id) { return {{"bicycle_id", std::to_string(id)}}; }
}  // namespace

PlantMetrics::PlantMetrics(const live::ListenAddress& where, std::uint32_t id, double period_s)
    : period_s_(period_s),
      periods_(registry_.AddCounter("riderless_plant_periods_total", "Control periods run.",
                                    Bicycle(id))),
      late_(registry_.AddCounter("riderless_plant_commands_late_total",
                                 "Periods whose newest command answered an earlier state.",
                                 Bicycle(id))),
      missing_(registry_.AddCounter("riderless_plant_commands_missing_total",
                                    "Periods with no command at all (the last torque held).",
                                    Bicycle(id))),
      saturated_s_(registry_.AddCounter("riderless_saturation_seconds_total",
                                        "Time the applied torque was at the actuator limit.",
                                        Bicycle(id))),
      overruns_(registry_.AddCounter("riderless_plant_period_overruns_total",
                                     "Periods that ran past the start of the next (skipped).",
                                     Bicycle(id))),
      takeovers_(registry_.AddCounter("riderless_commander_changes_total",
                                      "Takeovers after the handshake: another controller's "
                                      "commands applied.",
                                      Bicycle(id))),
      foreign_(registry_.AddCounter("riderless_foreign_commands_total",
                                    "Commands from writers reported as disagreeing with the "
                                    "controller in charge, never applied.",
                                    Bicycle(id))),
      conflicts_(registry_.AddCounter("riderless_command_conflicts_total",
                                      "Two different answers to one state under one writer GUID "
                                      "(a forged GUID): that writer's answer was void.",
                                      Bicycle(id))),
      link_errors_(registry_.AddCounter("riderless_link_errors_total",
                                        "Frames the board link refused or lost (--hardware).",
                                        Bicycle(id))),
      commander_source_(registry_.AddGauge("riderless_plant_commander_source_id",
                                           "source_id of the controller in charge (0: none yet).",
                                           Bicycle(id))),
      link_lost_(registry_.AddGauge("riderless_link_lost",
                                    "1 while the board link is down (--hardware).", Bicycle(id))),
      roll_(registry_.AddGauge("riderless_roll_radians", "Roll angle phi at the period's start.",
                               Bicycle(id))),
      steer_(registry_.AddGauge("riderless_steer_radians", "Steer angle delta.", Bicycle(id))),
      torque_(registry_.AddGauge("riderless_steer_torque_newton_meters",
                                 "Steering torque T_delta applied over the period.", Bicycle(id))),
      speed_(registry_.AddGauge("riderless_speed_meters_per_second", "Forward speed v.",
                                Bicycle(id))),
      latency_(registry_.AddHistogram("riderless_command_latency_seconds",
                                      "State sample to command arrival, on the plant's clock.",
                                      live::LatencyBucketsSeconds(), Bicycle(id))),
      wake_(registry_.AddHistogram("riderless_plant_wake_late_seconds",
                                   "How late the period's timer woke the loop.",
                                   live::LatencyBucketsSeconds(), Bicycle(id))) {
  live::AddProcessMetrics(registry_);
  http_ = std::make_unique<live::HttpServer>();
  http_->Metrics(registry_);
  http_->Start(where);
}

PlantMetrics::~PlantMetrics() { http_->Stop(); }

void PlantMetrics::OnPeriod(const CommandSample& c, const PeriodRecord& p,
                            std::int64_t wake_late_ns) noexcept {
  periods_.Add();
  if (c.status == CommandSample::Status::kMissing) {
    missing_.Add();
  } else {
    if (c.status == CommandSample::Status::kLate) late_.Add();
    latency_.Observe(c.latency_us / 1e6);
  }
  if (p.saturated) saturated_s_.Add(period_s_);
  roll_.Set(p.x[0]);
  steer_.Set(p.x[1]);
  torque_.Set(p.u_applied);
  speed_.Set(p.v);
  if (wake_late_ns >= 0) wake_.Observe(static_cast<double>(wake_late_ns) / 1e9);
}

void PlantMetrics::OnOwnership(const CommandArbiter& a) noexcept {
  takeovers_.Set(static_cast<double>(a.counts().changes));
  foreign_.Set(static_cast<double>(a.counts().foreign));
  conflicts_.Set(static_cast<double>(a.counts().conflicts));
  commander_source_.Set(static_cast<double>(a.commander_source_id()));
}

void PlantMetrics::OnLink(const PlantState& s) noexcept {
  link_lost_.Set(s.link_lost ? 1 : 0);
  link_errors_.Set(static_cast<double>(s.link_errors));
}

}  // namespace riderless::plant
