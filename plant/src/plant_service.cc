#include "plant_service.h"

#include <time.h>

#include <cerrno>

#include <atomic>
#include <memory>
#include <thread>

#include <spdlog/spdlog.h>

#include "bus_command_source.h"
#include "riderless/bus/bus.h"
#include "riderless/plant/plant_loop.h"
#include "riderless/plant/recorder.h"
#include "riderless/plant/run_summary.h"
#include "riderless/process/watchdog.h"
#include "riderless/stats/latency_histogram.h"
#include "riderless/process/realtime.h"
#include "riderless/process/shutdown.h"

namespace riderless::plant {
namespace {

timespec ToTimespec(std::int64_t ns) {
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace

nlohmann::json RunOnBus(BicycleSimulator& sim, const BusRunOptions& o) {
  auto participant = bus::CreateParticipant(o.bus);
  const int raised = process::RaiseMiddlewareThreads(o.rt);
  CommandDeadline deadline;
  deadline.lockstep = o.lockstep;
  deadline.period_ns = static_cast<std::int64_t>(sim.period() * 1e9 + 0.5);
  deadline.lockstep_timeout_ns = o.lockstep_timeout_ms * 1'000'000;
  deadline.uncontrolled = !o.controlled;
  BusCommandSource source(*participant, sim, o.bicycle_id, o.model_name,
                          sim.config().torque_limit, deadline, process::ProcessSourceId());
  // Under systemd (Type=notify): ready once on the bus; fed from the loop below.
  process::Watchdog watchdog;
  watchdog.Ready(o.controlled ? "on the bus, waiting for a controller" : "on the bus");

  if (o.controlled) {
    spdlog::info("waiting up to {:.0f} s for a controller on domain {} ({})",
                 o.wait_for_controller_s, o.bus.domain_id, bus::ToString(o.bus.middleware));
    if (!source.Handshake(sim.read(), static_cast<std::int64_t>(o.wait_for_controller_s * 1e9))) {
      throw std::runtime_error("no controller answered within " +
                               std::to_string(o.wait_for_controller_s) +
                               " s: is riderless-controller running on domain " +
                               std::to_string(o.bus.domain_id) + " with a matching --bicycle-id?");
    }
    spdlog::info("controller answered; starting the run");
  }

  std::unique_ptr<Recorder> recorder;
  if (!o.record_path.empty()) {
    recorder = std::make_unique<Recorder>(
        o.record_path, o.record_legs ? RecordColumns::kWithLegs : RecordColumns::kStandard);
  }
  RunSummary summary(sim.period());
  PlantLoop loop(sim, source, summary, recorder.get(), o.duration_s);

  // Said by this thread, not the loop: rejected-command bursts, counted by the loop.
  std::atomic<std::uint64_t> bursts{0};
  std::atomic<bool> finished{false};
  std::thread reporter([&] {
    std::uint64_t said = 0;
    while (!finished.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      if (const auto b = bursts.load(); b != said) {
        spdlog::warn("{} burst(s) of rejected steering commands (non-finite or |u| > {} N·m): "
                     "the last valid torque was held",
                     b - said, sim.config().plausible_torque);
        said = b;
      }
    }
  });

  const nlohmann::json rt =
      process::EnterRealtime(o.rt);
  stats::LatencyHistogram wake_jitter(20'000);  // wake-up lateness against the timer
  std::uint64_t overruns = 0;
  const std::int64_t period_ns = deadline.period_ns;
  std::int64_t next = bus::MonotonicNowNs();
  const std::int64_t run_start = next;
  for (;;) {
    if (process::ShutdownRequested()) break;
    const std::int64_t start = o.lockstep ? bus::MonotonicNowNs() : next;
    if (!o.lockstep) wake_jitter.Record(bus::MonotonicNowNs() - next);
    source.SetPeriodStart(start);
    const PlantLoop::TickResult r = loop.Tick();
    watchdog.Beat();
    if (!r.ran) break;
    if (r.command.status != CommandSample::Status::kMissing &&
        sim.last_period().status == CommandStatus::kRejected) {
      source.CountRejected();
    }
    if (r.rejected_burst_started) bursts.fetch_add(1);
    if (!o.lockstep) {
      next += period_ns;
      const std::int64_t now = bus::MonotonicNowNs();
      if (now > next) {
        // This period ran past the start of the next: skip ahead rather than run a burst
        // of catch-up periods, and count it.
        ++overruns;
        next += ((now - next) / period_ns + 1) * period_ns;
      }
      const timespec ts = ToTimespec(next);
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
        if (process::ShutdownRequested()) break;
      }
    }
  }
  const double wall_s = static_cast<double>(bus::MonotonicNowNs() - run_start) / 1e9;
  // Real time: the state the loop stopped at is the state at `next` (the period it did not
  // run, or the one a shutdown interrupted the sleep for). Before the reporter's join, which
  // can take its 50 ms sleep: a late final state reads as jitter to the monitor.
  source.PublishFinal(sim.read(), o.lockstep ? bus::MonotonicNowNs() : next);
  finished.store(true);
  reporter.join();
  loop.Finish();
  if (recorder) {
    recorder->Stop();
    summary.SetDroppedRows(recorder->dropped());
  }
  nlohmann::json out = summary.ToJson();
  out["mode"] = o.lockstep ? "lockstep" : "realtime";
  out["middleware"] = std::string(bus::ToString(o.bus.middleware));
  out["domain"] = o.bus.domain_id;
  out["rt"] = rt;
  if (o.rt.enabled) out["rt"]["middleware_threads_raised"] = raised;
  out["wall_time_s"] = wall_s;
  // Lockstep: how fast the loop goes through the middleware (periods per wall-clock second).
  out["periods_per_s"] = wall_s > 0 ? static_cast<double>(out["periods"].get<std::uint64_t>()) / wall_s : 0.0;
  if (!o.lockstep) {
    out["period_jitter_us"] = wake_jitter.ToJson();
    out["period_overruns"] = overruns;
  }
  return out;
}

}  // namespace riderless::plant
