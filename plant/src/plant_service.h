#pragma once

// riderless-plant on the bus: the real-time mode (an absolute-time 10 ms timer) and the
// lockstep mode (time advances when the answering command arrives). Private to plant/.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "riderless/bus/options.h"
#include "riderless/process/realtime.h"
#include "riderless/plant/bicycle_simulator.h"
#include "riderless/plant/link_command_source.h"

namespace riderless::plant {

struct BusRunOptions {
  bus::BusOptions bus;
  bool lockstep = false;
  bool controlled = true;
  std::uint32_t bicycle_id = 1;
  std::string model_name;
  double wait_for_controller_s = 15;       ///< handshake timeout before the run starts
  std::int64_t lockstep_timeout_ms = 1000;  ///< lockstep: a command later than this is missing
  process::RealtimeRequest rt;              ///< SCHED_FIFO, locked memory, pinned CPU
  double duration_s = 10.5;
  std::string record_path;
  bool record_legs = false;                 ///< the record also has the latency's legs
  bool record_estimate = false;             ///< ... and the estimate beside the true state
  std::string http;                         ///< --http ADDR:PORT for /metrics; empty: off
  /// --link: the commands through a modelled link (in lockstep the only latency the bicycle
  /// feels; in real time added to the measured one). inner_latency_felt is set by the mode.
  std::optional<LinkOptions> link;
  /// The oldest a late command may be and still be applied (--gains's delay margin per
  /// speed, or --staleness-budget-ms).
  StalenessBudget staleness;
  /// Real time: the periods start at the instants k·T + phase_ms of the host's monotonic
  /// clock (a fleet's bicycles take turns, bus/fleet_layout.h); none: where the run began.
  std::optional<double> phase_ms;
};

/// Runs the scenario already loaded into `sim` over the bus; returns the run summary (the
/// same object as the offline mode's, plus timing of the loop itself).
nlohmann::json RunOnBus(BicycleSimulator& sim, const BusRunOptions& options);

}  // namespace riderless::plant
