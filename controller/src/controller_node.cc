#include "controller_node.h"

#include <poll.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>

#include <spdlog/spdlog.h>

#include "bus_loop_io.h"
#include "riderless/gains/gain_schedule.h"
#include "riderless/process/shutdown.h"

namespace riderless::controller {
namespace {

using std::chrono::milliseconds;


}  // namespace

ControllerNode::ControllerNode(ControllerOptions options, ScheduleLoader loader)
    : options_(std::move(options)),
      loader_(std::move(loader)),
      law_(options_.blend_periods),
      source_id_(process::ProcessSourceId()) {
  participant_ = bus::CreateParticipant(options_.bus);
  // Only this bicycle's states and pushes reach the readers: on a domain of many bicycles
  // the 10 ms loop wakes for its own states alone.
  // The loop keeps its own time (its wait's timeout, the failsafe); the monitor counts DDS's
  // deadline misses on readers of its own.
  states_ = participant_->CreateReader<bus::State>(
      {.bicycle_id = options_.bicycle_id, .request_deadline = false});
  statuses_ = participant_->CreateReader<bus::PlantStatus>({options_.bicycle_id});
  commands_ = participant_->CreateWriter<bus::Command>(
      {.ownership_strength = options_.ownership_strength, .bicycle_id = options_.bicycle_id});
  pushes_ = participant_->CreateReader<bus::GainSchedule>({options_.bicycle_id});
  acks_ = participant_->CreateWriter<bus::GainScheduleAck>({.bicycle_id = options_.bicycle_id});
  loop_inputs_ = std::make_unique<BusLoopInputs>(*states_);
  loop_outputs_ = std::make_unique<BusLoopOutputs>(*commands_);
  loop_ = std::make_unique<ControllerLoop>(
      ControllerLoopOptions{.bicycle_id = options_.bicycle_id,
                            .source_id = source_id_,
                            .ownership_strength = options_.ownership_strength,
                            .period_ns = std::chrono::nanoseconds(bus::kControlPeriod).count(),
                            .failsafe_periods = options_.failsafe_periods,
                            .inject_delay_ns = options_.inject_delay_us * 1000,
                            .predict = options_.predict},
      law_, *loop_inputs_, *loop_outputs_);
}

ControllerNode::~ControllerNode() = default;

void ControllerNode::Submit(const std::string& document, const std::string& source,
                            std::uint64_t request_id) {
  std::optional<PlantFacts> plant;
  {
    std::lock_guard lock(loader_mutex_);
    plant = plant_;
  }
  // The parser refuses a document over its limits before it parses anything (issue 10).
  Acknowledge(loader_.Load(document, source, plant), source, request_id);
}

void ControllerNode::TakePlantStatus() {
  bus::PlantStatus s;
  while (statuses_->Take(s)) {
    if (s.bicycle_id != options_.bicycle_id) continue;
    std::optional<PlantFacts> facts = PlantFactsFrom(s);
    std::lock_guard lock(loader_mutex_);
    const bool news = s.source_id != plant_source_ || facts.has_value() != plant_.has_value() ||
                      (facts && (facts->model_name != plant_->model_name ||
                                 facts->actuator_limit != plant_->actuator_limit));
    if (!news) continue;
    if (facts) {
      spdlog::info("plant {} of bicycle {}: model '{}', actuator limit {} N·m", s.source_id,
                   s.bicycle_id, facts->model_name, facts->actuator_limit);
    } else {
      spdlog::warn("plant {} of bicycle {} reports model '{}' and an actuator limit of {} N·m, "
                   "which no plant has: schedules are not checked against it",
                   s.source_id, s.bicycle_id, s.model_name.str(), s.actuator_limit);
    }
    plant_source_ = s.source_id;
    plant_ = std::move(facts);
  }
}

bool ControllerNode::SubmitFile(const std::string& path) {
  std::string doc;
  try {
    doc = gains::ReadGainScheduleFile(path);
  } catch (const std::exception& e) {
    LoadResult refused;
    refused.reason = e.what();
    Acknowledge(std::move(refused), path, 0);
    return false;
  }
  Submit(doc, path, 0);
  return true;
}

void ControllerNode::Acknowledge(LoadResult r, const std::string& source,
                                 std::uint64_t request_id) {
  bus::GainScheduleAck ack;
  ack.bicycle_id = options_.bicycle_id;
  ack.source_id = source_id_;
  ack.request_id = request_id;
  ack.schedule_id = r.schedule_id;
  ack.accepted = r.accepted();
  ack.reason = r.reason;
  {
    std::lock_guard lock(loader_mutex_);
    if (r.accepted()) {
      active_id_ = r.schedule_id;
      ++accepted_;
      law_.Publish(std::move(r.schedule));
    } else {
      ++rejected_;
    }
    ack.active_schedule_id = active_id_;
    swaps_.push_back({{"source", source},
                      {"request_id", request_id},
                      {"schedule_id", r.schedule_id},
                      {"accepted", ack.accepted},
                      {"reason", r.reason},
                      {"active_schedule_id", active_id_}});
  }
  if (ack.accepted) {
    spdlog::info("gain schedule '{}' from {} accepted; the loop switches at its next period",
                 r.schedule_id, source);
  } else {
    spdlog::error("gain schedule from {} rejected, '{}' stays active: {}", source,
                  ack.active_schedule_id.str(), r.reason);
  }
  // File loads are acknowledged too, with request_id 0.
  if (!acks_->Write(ack)) {
    std::lock_guard lock(loader_mutex_);
    ++acks_dropped_;
    spdlog::error("the acknowledgement of {} could not be sent", source);
  }
}

void ControllerNode::LoaderLoop() {
  // A schedule's closed-loop check is ~70 ms of arithmetic: run it below the middleware's
  // receive threads, which the 10 ms loop depends on (nice 10 for this thread only).
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
  // Watch the folder, not the file: replacing a file by rename (the atomic way, and what
  // riderless-synth does) gives the path a new inode that a watch on the old one misses.
  int inotify_fd = -1;
  std::string watched_name;
  if (options_.watch_file && !options_.gains_path.empty()) {
    const std::filesystem::path p = std::filesystem::absolute(options_.gains_path);
    watched_name = p.filename().string();
    inotify_fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (inotify_fd < 0 ||
        inotify_add_watch(inotify_fd, p.parent_path().c_str(), IN_CLOSE_WRITE | IN_MOVED_TO) < 0) {
      spdlog::warn("cannot watch {} for changes; pushes over the bus still work",
                   options_.gains_path);
    }
  }
  alignas(inotify_event) char buf[4096];
  bool was_failsafe = false;
  bool was_ended = false;
  std::uint64_t invalid_logged = 0;
  while (!stop_.load()) {
    TakePlantStatus();  // first: a push is checked against the newest facts
    // Pushes over the bus.
    if (pushes_->Wait(milliseconds(20))) {
      bus::GainSchedule push;
      while (pushes_->Take(push)) {
        if (push.bicycle_id != options_.bicycle_id) continue;
        Submit(push.document, "push " + std::to_string(push.request_id), push.request_id);
      }
    }
    // The file replaced on disk.
    if (inotify_fd >= 0) {
      bool changed = false;
      for (;;) {
        const ssize_t n = read(inotify_fd, buf, sizeof buf);
        if (n <= 0) break;
        for (char* p = buf; p < buf + n;) {
          const auto* ev = reinterpret_cast<const inotify_event*>(p);
          if (ev->len > 0 && watched_name == ev->name) changed = true;
          p += sizeof(inotify_event) + ev->len;
        }
      }
      if (changed) SubmitFile(options_.gains_path);
    }
    law_.Reclaim();
    // What the loop only counted, said here, once per change.
    const ControllerLoopStats& st = loop_->stats();
    const bool fs = st.in_failsafe.load();
    if (fs != was_failsafe) {
      if (fs) {
        spdlog::warn("failsafe: no valid state for {} periods, commanding zero torque",
                     options_.failsafe_periods);
      } else {
        spdlog::info("failsafe cleared: valid states again");
      }
      was_failsafe = fs;
    }
    if (const bool ended = st.plant_ended.load(); ended != was_ended) {
      if (ended) spdlog::info("the plant ended its run; waiting for the next one (no failsafe)");
      was_ended = ended;
    }
    if (const auto inv = st.invalid_states.load(); inv != invalid_logged) {
      spdlog::warn("{} state sample(s) skipped as non-finite or impossible ({} in all)",
                   inv - invalid_logged, inv);
      invalid_logged = inv;
    }
  }
  if (inotify_fd >= 0) close(inotify_fd);
}

void ControllerNode::RealtimeLoop() {
  {
    nlohmann::json granted = process::EnterRealtime(options_.rt);
    std::lock_guard lock(loader_mutex_);
    rt_granted_ = std::move(granted);
    if (options_.rt.enabled) rt_granted_["middleware_threads_raised"] = middleware_threads_raised_;
  }
  while (!stop_.load(std::memory_order_relaxed)) {
    loop_->RunOnce();
    watchdog_.Beat();  // one relaxed increment: systemd's watchdog is fed off this thread
  }
}

int ControllerNode::Run() {
  process::InstallShutdownHandlers();
  spdlog::info("controller of bicycle {}: source_id {}, OWNERSHIP_STRENGTH {} ({})",
               options_.bicycle_id, source_id_, options_.ownership_strength,
               options_.ownership_strength >= kPrimaryStrength ? "primary" : "standby");
  if (!options_.gains_path.empty()) {
    SubmitFile(options_.gains_path);
    std::lock_guard lock(loader_mutex_);
    if (accepted_ == 0) {
      throw std::invalid_argument(options_.gains_path +
                                  ": rejected at start, see above; fix the file or pass another --gains");
    }
  }
  const int raised = process::RaiseMiddlewareThreads(options_.rt);
  {
    std::lock_guard lock(loader_mutex_);
    middleware_threads_raised_ = raised;
  }
  if (!options_.http.empty()) StartHttp();
  std::thread loader([this] { LoaderLoop(); });
  std::thread loop([this] { RealtimeLoop(); });
  watchdog_.Ready("controlling bicycle " + std::to_string(options_.bicycle_id));
  const auto start = std::chrono::steady_clock::now();
  while (!process::ShutdownRequested()) {
    std::this_thread::sleep_for(milliseconds(20));
    if (options_.duration_s > 0 &&
        std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(options_.duration_s)) {
      break;
    }
  }
  stop_.store(true);
  loop.join();
  loader.join();
  if (http_) http_->Stop();
  return 0;
}

nlohmann::json ControllerNode::Summary() const {
  std::lock_guard lock(loader_mutex_);
  const ControllerLoopStats& st = loop_->stats();
  return {{"ownership_strength", options_.ownership_strength},
          {"role", options_.ownership_strength >= kPrimaryStrength ? "primary" : "standby"},
          {"states", st.states.load()},
          {"commands", st.commands.load()},
          {"commands_dropped", st.commands_dropped.load()},
          {"saturated_commands", st.saturated.load()},
          {"speed_clamped_commands", st.speed_clamped.load()},
          {"invalid_states", st.invalid_states.load()},
          {"foreign_states", st.foreign_states.load()},
          {"failsafe_entries", st.failsafe_entries.load()},
          {"failsafe_commands", st.failsafe_commands.load()},
          {"plant_runs_ended", st.runs_ended.load()},
          {"schedules_accepted", accepted_},
          {"schedules_rejected", rejected_},
          {"acks_dropped", acks_dropped_},
          {"swaps_applied", st.swaps_applied.load()},
          {"active_schedule_id", active_id_},
          {"compute_us", loop_->compute_ns().ToJson()},
          {"sample_to_send_us", loop_->sample_to_send_ns().ToJson()},
          {"rt", rt_granted_},
          {"swaps", swaps_}};
}

}  // namespace riderless::controller
