#include "plant_service.h"

#include <time.h>

#include <cerrno>

#include <atomic>
#include <memory>
#include <thread>

#include <spdlog/spdlog.h>

#include "bus_command_source.h"
#include "plant_metrics.h"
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

// Says, off the real-time path, what the loop only counted: each writer once when it is
// reported as disagreeing with the controller in charge, and every change of charge.
class OwnershipReporter {
 public:
  explicit OwnershipReporter(const BusCommandSource& source) : source_(source) {}
  void Report() {
    const ArbiterView v = source_.View();
    for (std::size_t i = 0; i < v.n_writers; ++i) {
      const WriterReport& w = v.writers[i];
      if (w.standing != Standing::kDisagreeing || Said(w.writer)) continue;
      spdlog::error("command writer {} (source_id {}{}, claiming strength {}) disagreed with the "
                    "controller in charge {} times (last by {:.3f} N·m): reported; its commands "
                    "are counted (foreign_commands), never applied",
                    w.writer.ToString(), w.source_id,
                    w.shares_source_id ? ", shared with another writer" : "", w.strength,
                    w.disagreements, w.last_difference);
      said_[said_n_++ % said_.size()] = w.writer;
    }
    if (const std::uint64_t n = source_.takeovers_count(); n != takeovers_said_) {
      std::size_t kept = 0;
      const BusCommandSource::Takeover* t = source_.takeovers(kept);
      for (std::uint64_t i = takeovers_said_; i < n && i < kept; ++i) {
        spdlog::warn("controller {} (source_id {}) took charge at period {}: {} missed it",
                     t[i].writer.ToString(), t[i].source_id, t[i].period,
                     t[i].previous.ToString());
      }
      takeovers_said_ = n;
    }
  }

 private:
  bool Said(const bus::WriterId& w) const {
    for (const auto& s : said_) {
      if (s == w) return true;
    }
    return false;
  }
  const BusCommandSource& source_;
  std::array<bus::WriterId, 4 * CommandArbiter::kCapacity> said_{};
  std::size_t said_n_ = 0;
  std::uint64_t takeovers_said_ = 0;
};

nlohmann::json ArbitrationCounts(const ArbiterCounts& c) {
  return {{"periods", c.periods},         {"commander", c.commander},
          {"late", c.late},               {"failsafe", c.failsafe},
          {"missing", c.missing},         {"offered", c.offered},
          {"duplicates", c.duplicates},   {"conflicts", c.conflicts},
          {"older_state", c.older_state}, {"after_deadline", c.after_deadline},
          {"unknown_state", c.unknown_state}, {"invalid", c.invalid},
          {"failsafe_commands", c.failsafe_commands}, {"reported", c.reported},
          {"refused", c.refused},         {"unnamed", c.unnamed},
          {"evictions", c.evictions}};
}

nlohmann::json OwnershipSummary(const BusCommandSource& source) {
  const ArbiterView v = source.View();
  nlohmann::json foreign = nlohmann::json::array();
  nlohmann::json standbys = nlohmann::json::array();
  for (std::size_t i = 0; i < v.n_writers; ++i) {
    const WriterReport& w = v.writers[i];
    if (w.standing == Standing::kCommander) continue;
    nlohmann::json j = {{"writer", w.writer.ToString()},
                        {"source_id", w.source_id},
                        {"strength", w.strength},
                        {"commands", w.commands},
                        {"standing", ToString(w.standing)},
                        {"agreements", w.agreements},
                        {"disagreements", w.disagreements},
                        {"excused", w.excused},
                        {"shares_source_id", w.shares_source_id}};
    if (w.standing == Standing::kDisagreeing) {
      j["last_difference_nm"] = w.last_difference;
      foreign.push_back(std::move(j));
    } else {
      standbys.push_back(std::move(j));
    }
  }
  std::size_t n = 0;
  const BusCommandSource::Takeover* t = source.takeovers(n);
  nlohmann::json takeovers = nlohmann::json::array();
  for (std::size_t i = 0; i < n; ++i) {
    takeovers.push_back({{"period", t[i].period},
                         {"period_start_ns", t[i].period_start_ns},
                         {"writer", t[i].writer.ToString()},
                         {"source_id", t[i].source_id},
                         {"strength", t[i].strength},
                         {"previous", t[i].previous.ToString()}});
  }
  // held_commands.standing_by: the name before issue 24, kept for readers of old summaries.
  return {{"foreign_commands", v.counts.foreign},
          {"foreign_writers", foreign},
          {"standbys", standbys},
          {"held_commands", {{"standing_by", standbys}, {"unnamed", v.counts.unnamed}}},
          {"commander", {{"writer", v.commander.ToString()},
                         {"source_id", v.commander_source_id},
                         {"strength", v.commander_strength}}},
          {"commander_changes", v.counts.changes},
          {"takeovers", takeovers},
          {"arbitration", ArbitrationCounts(v.counts)}};
}

// What is said off the loop's thread, every 50 ms: changes of the controller in charge and
// of held writers, and the bursts of rejected commands the loop counts.
class SideReporter {
 public:
  SideReporter(const BusCommandSource& source, double plausible_torque)
      : thread_([this, &source, plausible_torque] { Run(source, plausible_torque); }) {}
  ~SideReporter() { Stop(); }
  void CountBurst() { bursts_.fetch_add(1); }
  void Stop() {
    finished_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  void Run(const BusCommandSource& source, double plausible_torque) {
    std::uint64_t said = 0;
    OwnershipReporter ownership(source);
    while (!finished_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ownership.Report();
      if (const auto b = bursts_.load(); b != said) {
        spdlog::warn("{} burst(s) of rejected steering commands (non-finite or |u| > {} N·m): "
                     "the last valid torque was held",
                     b - said, plausible_torque);
        said = b;
      }
    }
  }
  std::atomic<std::uint64_t> bursts_{0};
  std::atomic<bool> finished_{false};
  std::thread thread_;  // last: starts once the counters exist
};

// Before the run: the handshake (BusCommandSource::Handshake); throws when no controller
// answers in time.
void WaitForController(BusCommandSource& source, const PlantState& initial, const BusRunOptions& o) {
  spdlog::info("waiting up to {:.0f} s for a controller on domain {} ({})", o.wait_for_controller_s,
               o.bus.domain_id, bus::ToString(o.bus.middleware));
  if (!source.Handshake(initial, static_cast<std::int64_t>(o.wait_for_controller_s * 1e9))) {
    throw std::runtime_error("no controller answered within " +
                             std::to_string(o.wait_for_controller_s) +
                             " s: is riderless-controller running on domain " +
                             std::to_string(o.bus.domain_id) + " with a matching --bicycle-id?");
  }
  const ArbiterView v = source.View();
  spdlog::info("controller {} (source_id {}, strength {}) answered; starting the run",
               v.commander.ToString(), v.commander_source_id, v.commander_strength);
}

// Real time: the start of the period after `next`, slept to. A period that ran past the
// start of the next skips ahead rather than running a burst of catch-up periods, and is
// counted.
std::int64_t SleepToNextPeriod(std::int64_t next, std::int64_t period_ns, std::uint64_t& overruns,
                               PlantMetrics* metrics) {
  next += period_ns;
  const std::int64_t now = bus::MonotonicNowNs();
  if (now > next) {
    ++overruns;
    if (metrics) metrics->OnOverrun();
    next += ((now - next) / period_ns + 1) * period_ns;
  }
  const timespec ts = ToTimespec(next);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (process::ShutdownRequested()) break;
  }
  return next;
}

// Real time: the start of the first period, now or with a phase the next instant k·T +
// phase of the monotonic clock, slept to.
std::int64_t FirstPeriodStart(std::int64_t period_ns, std::optional<double> phase_ms) {
  const std::int64_t now = bus::MonotonicNowNs();
  if (!phase_ms) return now;
  const auto phase = static_cast<std::int64_t>(*phase_ms * 1e6);
  const std::int64_t first = ((now - phase) / period_ns + 1) * period_ns + phase;
  const timespec ts = ToTimespec(first);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    if (process::ShutdownRequested()) break;
  }
  return first;
}

// --link: the commands through a modelled link; null without one.
std::unique_ptr<LinkCommandSource> MakeLink(CommandSource& source, const BusRunOptions& o,
                                            double period_s) {
  if (!o.link) return nullptr;
  LinkOptions lo = *o.link;
  lo.inner_latency_felt = !o.lockstep;
  spdlog::info("commands through a modelled link: {} ({}), staleness budget {}", lo.spec.name,
               ToSpec(lo.spec), lo.budget.Describe());
  return std::make_unique<LinkCommandSource>(source, lo, period_s);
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
  deadline.staleness = o.staleness;
  BusCommandSource source(*participant, sim, o.bicycle_id, o.model_name,
                          sim.config().torque_limit, deadline, process::ProcessSourceId());
  // Under systemd (Type=notify): ready once on the bus; fed from the loop below.
  process::Watchdog watchdog;
  watchdog.Ready(o.controlled ? "on the bus, waiting for a controller" : "on the bus");

  if (o.controlled) WaitForController(source, sim.read(), o);

  std::unique_ptr<Recorder> recorder;
  if (!o.record_path.empty()) {
    recorder = std::make_unique<Recorder>(
        o.record_path,
        RecordLayout{o.record_legs ? RecordColumns::kWithLegs : RecordColumns::kStandard, o.record_estimate});
  }
  std::unique_ptr<PlantMetrics> metrics;
  if (!o.http.empty()) {
    metrics = std::make_unique<PlantMetrics>(live::ParseListenAddress(o.http), o.bicycle_id,
                                             sim.period());
    spdlog::info("/metrics on http://{}", o.http);
  }
  RunSummary summary(sim.period());
  // Real time: the bicycle feels each command's measured latency. Lockstep: simulated time
  // waits for the command, so its wall-clock latency is no time the bicycle lives through.
  const std::unique_ptr<LinkCommandSource> link = MakeLink(source, o, sim.period());
  CommandSource& commands = link ? static_cast<CommandSource&>(*link) : source;
  PlantLoop loop(sim, commands, summary, recorder.get(), o.duration_s,
                 o.lockstep ? PlantLoop::Latency::kIgnored : PlantLoop::Latency::kFelt);

  SideReporter reporter(source, sim.config().plausible_torque);

  const nlohmann::json rt =
      process::EnterRealtime(o.rt);
  stats::LatencyHistogram wake_jitter(20'000);  // wake-up lateness against the timer
  std::uint64_t overruns = 0;
  const std::int64_t period_ns = deadline.period_ns;
  std::int64_t next = o.lockstep ? bus::MonotonicNowNs() : FirstPeriodStart(period_ns, o.phase_ms);
  const std::int64_t run_start = next;
  for (;;) {
    if (process::ShutdownRequested()) break;
    const std::int64_t start = o.lockstep ? bus::MonotonicNowNs() : next;
    const std::int64_t wake_late = o.lockstep ? -1 : bus::MonotonicNowNs() - next;
    if (!o.lockstep) wake_jitter.Record(wake_late);
    source.SetPeriodStart(start);
    const PlantLoop::TickResult r = loop.Tick();
    watchdog.Beat();
    if (!r.ran) break;
    if (r.command.status != CommandSample::Status::kMissing &&
        sim.last_period().status == CommandStatus::kRejected) {
      source.CountRejected();
    }
    if (r.rejected_burst_started) reporter.CountBurst();
    if (metrics) {
      metrics->OnPeriod(r.command, sim.last_period(), wake_late);
      metrics->OnOwnership(source.arbiter());
    }
    if (!o.lockstep) next = SleepToNextPeriod(next, period_ns, overruns, metrics.get());
  }
  const double wall_s = static_cast<double>(bus::MonotonicNowNs() - run_start) / 1e9;
  // Real time: the state the loop stopped at is the state at `next` (the period it did not
  // run, or the one a shutdown interrupted the sleep for). Before the reporter's join, which
  // can take its 50 ms sleep: a late final state reads as jitter to the monitor.
  source.PublishFinal(sim.read(), o.lockstep ? bus::MonotonicNowNs() : next);
  reporter.Stop();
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
  out["states_dropped"] = source.states_dropped();
  out["statuses_dropped"] = source.statuses_dropped();
  out["wall_time_s"] = wall_s;
  // Lockstep: how fast the loop goes through the middleware (periods per wall-clock second).
  out["periods_per_s"] = wall_s > 0 ? static_cast<double>(out["periods"].get<std::uint64_t>()) / wall_s : 0.0;
  if (!o.lockstep) {
    out["period_jitter_us"] = wake_jitter.ToJson();
    out["period_overruns"] = overruns;
  }
  if (o.controlled) out.update(OwnershipSummary(source));
  if (link) out["link"] = ToJson(*link);
  return out;
}

}  // namespace riderless::plant
