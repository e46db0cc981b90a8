#pragma once

// riderless-plant's /metrics (--http): what each period did, stored by the loop into atomics
// (relaxed stores, no allocation, no lock) and rendered by the HTTP thread. Private to plant/.

#include <cstdint>
#include <memory>
#include <string>

#include "riderless/live/http_server.h"
#include "riderless/live/metrics.h"
#include "riderless/plant/command_arbiter.h"
#include "riderless/plant/command_source.h"
#include "riderless/plant/plant_interface.h"

namespace riderless::plant {

class PlantMetrics {
 public:
  /// Starts serving on `where` (throws std::runtime_error when it cannot listen).
  PlantMetrics(const live::ListenAddress& where, std::uint32_t bicycle_id, double period_s);
  ~PlantMetrics();

  /// **Real-time path**: one period's command and outcome; `wake_late_ns` how late the loop
  /// woke against its timer (negative: not known, lockstep).
  void OnPeriod(const CommandSample& command, const PeriodRecord& period,
                std::int64_t wake_late_ns) noexcept;
  void OnOverrun() noexcept { overruns_.Add(); }
  /// **Real-time path**: whose commands the plant applies, after the period.
  void OnOwnership(const CommandArbiter& arbiter) noexcept;
  /// **Real-time path**: the board link of a hardware gateway (riderless-plant --hardware).
  void OnLink(const PlantState& state) noexcept;

 private:
  live::Registry registry_;
  double period_s_;
  live::Counter &periods_, &late_, &missing_, &saturated_s_, &overruns_;
  live::Counter &takeovers_, &foreign_, &conflicts_, &link_errors_;
  live::Gauge &commander_source_, &link_lost_;
  live::Gauge &roll_, &steer_, &torque_, &speed_;
  live::Histogram &latency_, &wake_;
  std::unique_ptr<live::HttpServer> http_;
};

}  // namespace riderless::plant
