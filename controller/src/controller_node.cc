#include "controller_node.h"

#include <poll.h>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <spdlog/spdlog.h>

#include "riderless/service/shutdown.h"

namespace riderless::controller {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

// A state the law must not act on: not finite, or beyond what a bicycle can do (a roll past
// 90° has fallen, rates beyond 100 rad/s are a sensor fault, speeds outside −1..50 m/s too).
bool Plausible(const bus::State& s) {
  const double v[] = {s.phi, s.delta, s.phi_dot, s.delta_dot, s.speed};
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return std::abs(s.phi) <= M_PI / 2 && std::abs(s.delta) <= M_PI / 2 &&
         std::abs(s.phi_dot) <= 100 && std::abs(s.delta_dot) <= 100 && s.speed >= -1 &&
         s.speed <= 50;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

ControllerNode::ControllerNode(ControllerOptions options, ScheduleLoader loader)
    : options_(std::move(options)),
      loader_(std::move(loader)),
      law_(options_.blend_periods),
      source_id_(service::ProcessSourceId()) {
  participant_ = bus::CreateParticipant(options_.bus);
  // Only this bicycle's states and pushes reach the readers: on a domain of many bicycles
  // the 10 ms loop wakes for its own states alone.
  states_ = participant_->CreateReader<bus::State>({options_.bicycle_id});
  commands_ = participant_->CreateWriter<bus::Command>();
  pushes_ = participant_->CreateReader<bus::GainSchedule>({options_.bicycle_id});
  acks_ = participant_->CreateWriter<bus::GainScheduleAck>();
}

ControllerNode::~ControllerNode() = default;

std::optional<PlantFacts> ControllerNode::Plant() const {
  if (!plant_known_.load(std::memory_order_acquire)) return std::nullopt;
  return PlantFacts{plant_model_name_, plant_actuator_limit_.load()};
}

void ControllerNode::Submit(const std::string& document, const std::string& source,
                            std::uint64_t request_id, bool from_bus) {
  LoadResult r = loader_.Load(document, source, Plant());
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
  (void)from_bus;  // file loads are acknowledged too, with request_id 0
  acks_->Write(ack);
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
    // Pushes over the bus.
    if (pushes_->Wait(milliseconds(20))) {
      bus::GainSchedule push;
      while (pushes_->Take(push)) {
        if (push.bicycle_id != options_.bicycle_id) continue;
        Submit(push.document, "push " + std::to_string(push.request_id), push.request_id, true);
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
      if (changed) {
        try {
          Submit(ReadWholeFile(options_.gains_path), options_.gains_path, 0, false);
        } catch (const std::exception& e) {
          spdlog::error("{}", e.what());
        }
      }
    }
    law_.Reclaim();
    // What the loop only counted, said here, once per change.
    const bool fs = in_failsafe_.load();
    if (fs != was_failsafe) {
      if (fs) {
        spdlog::warn("failsafe: no valid state for {} periods, commanding zero torque",
                     options_.failsafe_periods);
      } else {
        spdlog::info("failsafe cleared: valid states again");
      }
      was_failsafe = fs;
    }
    if (const bool ended = plant_ended_.load(); ended != was_ended) {
      if (ended) spdlog::info("the plant ended its run; waiting for the next one (no failsafe)");
      was_ended = ended;
    }
    if (const auto inv = invalid_states_.load(); inv != invalid_logged) {
      spdlog::warn("{} state sample(s) skipped as non-finite or impossible ({} in all)",
                   inv - invalid_logged, inv);
      invalid_logged = inv;
    }
  }
  if (inotify_fd >= 0) close(inotify_fd);
}

void ControllerNode::RealtimeLoop() {
  {
    nlohmann::json granted = service::EnterRealtime(options_.rt);
    std::lock_guard lock(loader_mutex_);
    rt_granted_ = std::move(granted);
    if (options_.rt.enabled) rt_granted_["middleware_threads_raised"] = middleware_threads_raised_;
  }
  const nanoseconds period = bus::kControlPeriod;
  const std::int64_t failsafe_after_ns = options_.failsafe_periods * period.count();
  bus::State incoming, state;
  bus::Command cmd;
  cmd.bicycle_id = options_.bicycle_id;
  cmd.source_id = source_id_;
  std::int64_t last_valid_ns = bus::MonotonicNowNs();
  std::int64_t last_failsafe_cmd_ns = 0;
  std::uint64_t last_sequence = 0;
  std::uint32_t last_plant_source = 0;
  bool seen_plant = false;  // before the first valid state there is nothing to fail safe from
  ControlOutput out;
  while (!stop_.load(std::memory_order_relaxed)) {
    const bool ready = states_->Wait(period);
    const std::int64_t t_recv = bus::MonotonicNowNs();
    bool have = false;
    if (ready) {
      while (states_->Take(incoming)) {
        if (incoming.bicycle_id != options_.bicycle_id) {
          foreign_states_.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        // Newest wins; a restarted plant (new source) starts its sequence again.
        if (!have || incoming.source_id != state.source_id ||
            incoming.sequence_number >= state.sequence_number) {
          state = incoming;
          have = true;
        }
      }
    }
    if (have && state.run_ended) {
      // The plant's last state (sent more than once): its run is over. Nothing to answer and
      // nothing to fail safe from until a plant starts a run again.
      if (seen_plant || !plant_ended_.load(std::memory_order_relaxed)) {
        runs_ended_.fetch_add(1, std::memory_order_relaxed);
      }
      plant_ended_.store(true, std::memory_order_relaxed);
      seen_plant = false;
      have = false;
    } else if (have) {
      plant_ended_.store(false, std::memory_order_relaxed);
    }
    if (have) {
      states_seen_.fetch_add(1, std::memory_order_relaxed);
      if (!Plausible(state)) {
        invalid_states_.fetch_add(1, std::memory_order_relaxed);
        have = false;
      } else if (state.source_id == last_plant_source && state.sequence_number <= last_sequence &&
                 last_sequence != 0) {
        have = false;  // a duplicate or reordered old sample: nothing new to answer
      }
    }
    if (have) {
      seen_plant = true;
      last_valid_ns = t_recv;
      last_sequence = state.sequence_number;
      last_plant_source = state.source_id;
      if (!plant_known_.load(std::memory_order_relaxed)) {
        plant_model_name_ = state.model_name.str();  // once; allocation here is a one-off
        plant_actuator_limit_.store(state.actuator_limit);
        plant_known_.store(true, std::memory_order_release);
      }
      in_failsafe_.store(false, std::memory_order_relaxed);
      const ControlInput in{state.phi, state.delta, state.phi_dot, state.delta_dot, state.speed};
      const bool controlled = law_.Update(in, out);
      if (out.swapped) swaps_applied_.fetch_add(1, std::memory_order_relaxed);
      cmd.state_sequence_number = state.sequence_number;
      cmd.state_sample_time_ns = state.sample_time_ns;
      cmd.torque = controlled ? out.torque : 0.0;
      cmd.torque_unsaturated = controlled ? out.torque_unsaturated : 0.0;
      cmd.saturated = out.saturated;
      cmd.speed_clamped = out.speed_clamped;
      cmd.failsafe = !controlled;
      cmd.schedule_id = out.schedule_id;
      if (out.saturated) saturated_.fetch_add(1, std::memory_order_relaxed);
      if (out.speed_clamped) speed_clamped_.fetch_add(1, std::memory_order_relaxed);
      if (options_.inject_delay_us > 0) {
        const std::int64_t until = bus::MonotonicNowNs() + options_.inject_delay_us * 1000;
        while (bus::MonotonicNowNs() < until) {
        }
      }
      cmd.sent_time_ns = bus::MonotonicNowNs();
      cmd.compute_time_ns = cmd.sent_time_ns - t_recv;
      commands_->Write(cmd);
      commands_sent_.fetch_add(1, std::memory_order_relaxed);
      compute_ns_.Record(cmd.compute_time_ns);
      if (compute_seconds_ != nullptr) {
        compute_seconds_->Observe(static_cast<double>(cmd.compute_time_ns) / 1e9);
      }
      // Meaningful only with the plant on this host (one CLOCK_MONOTONIC); the plant's own
      // command_latency_ns is the cross-host figure.
      sample_to_send_ns_.Record(cmd.sent_time_ns - state.sample_time_ns);
    } else if (seen_plant && t_recv - last_valid_ns > failsafe_after_ns) {
      // No valid state for too long: say so with zero torque, once a period.
      if (!in_failsafe_.exchange(true, std::memory_order_relaxed)) {
        failsafe_entries_.fetch_add(1, std::memory_order_relaxed);
      }
      if (t_recv - last_failsafe_cmd_ns >= period.count()) {
        cmd.torque = 0;
        cmd.torque_unsaturated = 0;
        cmd.saturated = false;
        cmd.speed_clamped = false;
        cmd.failsafe = true;
        cmd.sent_time_ns = t_recv;
        cmd.compute_time_ns = 0;
        commands_->Write(cmd);
        failsafe_commands_.fetch_add(1, std::memory_order_relaxed);
        last_failsafe_cmd_ns = t_recv;
      }
    }
  }
}

int ControllerNode::Run() {
  service::InstallShutdownHandlers();
  if (!options_.gains_path.empty()) {
    std::string doc;
    try {
      doc = ReadWholeFile(options_.gains_path);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string(e.what()) + " (--gains)");
    }
    Submit(doc, options_.gains_path, 0, false);
    std::lock_guard lock(loader_mutex_);
    if (accepted_ == 0) {
      throw std::invalid_argument(options_.gains_path +
                                  ": rejected at start, see above; fix the file or pass another --gains");
    }
  }
  const int raised = service::RaiseMiddlewareThreads(options_.rt);
  {
    std::lock_guard lock(loader_mutex_);
    middleware_threads_raised_ = raised;
  }
  if (!options_.http.empty()) StartHttp();
  std::thread loader([this] { LoaderLoop(); });
  std::thread loop([this] { RealtimeLoop(); });
  const auto start = std::chrono::steady_clock::now();
  while (!service::ShutdownRequested()) {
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
  return {{"states", states_seen_.load()},
          {"commands", commands_sent_.load()},
          {"saturated_commands", saturated_.load()},
          {"speed_clamped_commands", speed_clamped_.load()},
          {"invalid_states", invalid_states_.load()},
          {"foreign_states", foreign_states_.load()},
          {"failsafe_entries", failsafe_entries_.load()},
          {"failsafe_commands", failsafe_commands_.load()},
          {"plant_runs_ended", runs_ended_.load()},
          {"schedules_accepted", accepted_},
          {"schedules_rejected", rejected_},
          {"swaps_applied", swaps_applied_.load()},
          {"active_schedule_id", active_id_},
          {"compute_us", compute_ns_.ToJson()},
          {"sample_to_send_us", sample_to_send_ns_.ToJson()},
          {"rt", rt_granted_},
          {"swaps", swaps_}};
}

}  // namespace riderless::controller
