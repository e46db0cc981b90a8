#pragma once

// The monitor loop's inputs and outputs in riderless-monitor (private to it): the bus's
// readers and Health writers, the log and the live view.
//
// Threads: one per reader, each blocked in Reader::Wait on our own thread (never a DDS
// listener thread), taking every sample the moment it arrives (state and command are
// keep-last-1: a late take would lose samples) and handing it over through a double buffer
// under a short lock. The loop's thread drains the buffers once a period.

#include <time.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <mutex>
#include <span>
#include <thread>
#include <utility>
#include <vector>

#include "health_writers.h"
#include "live_view.h"
#include "riderless/bus/bus.h"
#include "riderless/monitor/monitor_loop.h"
#include "riderless/monitor/output.h"

namespace riderless::monitor {

/// Samples of one topic taken by its reader thread, with the monitor time of each take.
template <typename T>
class Inbox {
 public:
  void Push(std::int64_t t, const T& s) {
    std::lock_guard lock(mu_);
    filling_.push_back(Taken<T>{t, s});
  }
  /// Swaps the buffers: the returned one holds everything pushed since the last call.
  std::span<const Taken<T>> Drain() {
    draining_.clear();
    std::lock_guard lock(mu_);
    std::swap(filling_, draining_);
    return draining_;
  }

 private:
  std::mutex mu_;
  std::vector<Taken<T>> filling_, draining_;
};

inline ReaderCounters Counters(const bus::ReaderStatus& s) {
  return {s.matched_writers, s.alive_writers, s.requested_deadline_missed, s.samples_lost};
}

class BusMonitorInputs final : public MonitorInputs {
 public:
  BusMonitorInputs(bus::Reader<bus::State>& states, bus::Reader<bus::PlantStatus>& statuses,
                   bus::Reader<bus::Command>& commands, bus::Reader<bus::GainScheduleAck>& acks)
      : states_(states), statuses_(statuses), commands_(commands), acks_(acks) {}
  ~BusMonitorInputs() override { Stop(); }
  BusMonitorInputs(const BusMonitorInputs&) = delete;
  BusMonitorInputs& operator=(const BusMonitorInputs&) = delete;

  /// Starts the reader threads: from here on every sample is taken as it arrives.
  void Start() {
    threads_.emplace_back([this] { ReadLoop(states_, state_in_); });
    threads_.emplace_back([this] { ReadLoop(statuses_, status_in_); });
    threads_.emplace_back([this] { ReadLoop(commands_, command_in_); });
    threads_.emplace_back([this] { ReadLoop(acks_, ack_in_); });
  }
  /// Stops and joins them (within a reader's 50 ms wait). Idempotent.
  void Stop() {
    stop_ = true;
    for (auto& t : threads_) t.join();
    threads_.clear();
  }

  void SleepUntil(std::int64_t t_ns) override {
    const timespec at{static_cast<time_t>(t_ns / 1'000'000'000),
                      static_cast<long>(t_ns % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
  }
  std::span<const Taken<bus::State>> TakeStates() override { return state_in_.Drain(); }
  std::span<const Taken<bus::PlantStatus>> TakeStatuses() override { return status_in_.Drain(); }
  std::span<const Taken<bus::Command>> TakeCommands() override { return command_in_.Drain(); }
  std::span<const Taken<bus::GainScheduleAck>> TakeAcks() override { return ack_in_.Drain(); }
  ReaderCounters StateReaderStatus() override { return Counters(states_.Status()); }
  ReaderCounters CommandReaderStatus() override { return Counters(commands_.Status()); }
  std::int64_t NowNs() override { return bus::MonotonicNowNs(); }

 private:
  template <typename T>
  void ReadLoop(bus::Reader<T>& reader, Inbox<T>& inbox) {
    T s;
    while (!stop_.load(std::memory_order_relaxed)) {
      if (!reader.Wait(std::chrono::milliseconds(50))) continue;
      while (reader.Take(s)) inbox.Push(bus::MonotonicNowNs(), s);
    }
  }

  bus::Reader<bus::State>& states_;
  bus::Reader<bus::PlantStatus>& statuses_;
  bus::Reader<bus::Command>& commands_;
  bus::Reader<bus::GainScheduleAck>& acks_;
  Inbox<bus::State> state_in_;
  Inbox<bus::PlantStatus> status_in_;
  Inbox<bus::Command> command_in_;
  Inbox<bus::GainScheduleAck> ack_in_;
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

/// A period's level changes to stdout (--json) or stderr, the live view (--http, may be
/// null), and Health on the bus (null with --no-health: nothing is sent, nothing dropped).
class ProcessMonitorOutputs final : public MonitorOutputs {
 public:
  ProcessMonitorOutputs(bool json, std::int64_t start_ns, HealthWriters* health, LiveView* view)
      : json_(json), start_ns_(start_ns), health_(health), view_(view) {}

  void OnPeriod(const MonitorPeriod& p) override {
    if (view_ != nullptr) {
      for (const auto& x : p.states) view_->OnState(x.sample);
      for (const auto& x : p.statuses) view_->OnStatus(x.sample);
      for (const auto& x : p.commands) view_->OnCommand(x.sample);
      for (const auto& e : p.events) view_->OnEvent(e);
      view_->OnTick(*p.summary, p.worst);
    }
    for (const auto& e : p.events) {
      if (json_) {
        std::cout << EventJson(e, start_ns_).dump() << "\n";
      } else {
        std::cerr << HumanLine(e, start_ns_) << "\n";
      }
    }
    if (!p.events.empty()) std::cout.flush();
  }
  bool WriteHealth(const bus::Health& h) override {
    return health_ == nullptr || health_->Write(h);
  }

 private:
  bool json_;
  std::int64_t start_ns_;
  HealthWriters* health_;
  LiveView* view_;
};

}  // namespace riderless::monitor
