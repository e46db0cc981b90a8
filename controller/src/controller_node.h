#pragma once

// The controller process: the real-time loop (state in → command out) and the loader
// thread (gain files and pushes in → acknowledgements out). Private to controller/.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "riderless/bus/bus.h"
#include "riderless/controller/gain_scheduled_controller.h"
#include "riderless/controller/schedule_loader.h"
#include "riderless/live/http_server.h"
#include "riderless/live/metrics.h"
#include "riderless/service/latency_histogram.h"
#include "riderless/service/realtime.h"

namespace riderless::controller {

struct ControllerOptions {
  bus::BusOptions bus;
  std::uint32_t bicycle_id = 1;
  std::string gains_path;          ///< loaded at start and watched for replacement
  bool watch_file = true;
  int failsafe_periods = 5;        ///< no valid state for this many periods: zero torque
  int blend_periods = 10;
  double duration_s = 0;           ///< 0: until SIGINT/SIGTERM
  std::int64_t inject_delay_us = 0;  ///< test aid: delay each command by this much
  bool json = false;
  service::RealtimeRequest rt;     ///< for the real-time loop's thread
  std::string http;                ///< --http ADDR:PORT for /metrics; empty: off
};

class ControllerNode {
 public:
  ControllerNode(ControllerOptions options, ScheduleLoader loader);
  ~ControllerNode();
  /// Runs until shutdown or the duration; returns the process exit code.
  int Run();
  /// The end-of-run summary (what `--json` prints).
  nlohmann::json Summary() const;

 private:
  void RealtimeLoop();
  void LoaderLoop();
  void Submit(const std::string& document, const std::string& source, std::uint64_t request_id,
              bool from_bus);
  std::optional<PlantFacts> Plant() const;
  /// --http: /metrics from the counters below, read at each scrape (controller_metrics.cc).
  void StartHttp();

  ControllerOptions options_;
  ScheduleLoader loader_;
  std::unique_ptr<bus::Participant> participant_;
  std::unique_ptr<bus::Reader<bus::State>> states_;
  std::unique_ptr<bus::Writer<bus::Command>> commands_;
  std::unique_ptr<bus::Reader<bus::GainSchedule>> pushes_;
  std::unique_ptr<bus::Writer<bus::GainScheduleAck>> acks_;
  GainScheduledController law_;
  std::uint32_t source_id_;

  std::atomic<bool> stop_{false};

  // Written by the loop, read by the loader and the summary (relaxed: statistics only).
  std::atomic<std::uint64_t> states_seen_{0}, commands_sent_{0}, saturated_{0},
      speed_clamped_{0}, invalid_states_{0}, failsafe_entries_{0}, failsafe_commands_{0},
      swaps_applied_{0}, foreign_states_{0}, runs_ended_{0};
  std::atomic<bool> in_failsafe_{false};
  std::atomic<bool> plant_ended_{false};  // the last state said run_ended
  std::atomic<bool> plant_known_{false};
  // Plant facts: the loop writes them once, before setting plant_known_.
  std::string plant_model_name_;
  std::atomic<double> plant_actuator_limit_{0};

  // Histograms are the loop's alone while it runs; read after it stopped.
  service::LatencyHistogram compute_ns_{20'000};
  service::LatencyHistogram sample_to_send_ns_{100'000};

  // --http: the loop observes into the histogram (lock-free) when there is one.
  std::unique_ptr<live::Registry> registry_;
  live::Histogram* compute_seconds_ = nullptr;
  std::unique_ptr<live::HttpServer> http_;

  // The loader's view.
  mutable std::mutex loader_mutex_;  // guards the fields below; never taken by the loop
  std::string active_id_;
  std::uint64_t accepted_ = 0, rejected_ = 0;
  nlohmann::json rt_granted_;
  int middleware_threads_raised_ = 0;
  nlohmann::json swaps_ = nlohmann::json::array();
};

}  // namespace riderless::controller
