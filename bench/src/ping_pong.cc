#include "riderless/bench/ping_pong.h"

#include <time.h>

#include <iostream>
#include <random>
#include <stdexcept>
#include <string>

#include "riderless/process/shutdown.h"

namespace riderless::bench {

void SleepUntil(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = t_ns / 1'000'000'000;
  ts.tv_nsec = t_ns % 1'000'000'000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

Measurement RunPing(bus::Participant& p, const PingOptions& o, Progress* progress) {
  auto states = p.CreateWriter<bus::State>();
  auto commands = p.CreateReader<bus::Command>();
  const std::int64_t budget = o.budget_ns > 0 ? o.budget_ns : o.period_ns;

  // Sequence numbers of this run start at a random point, so an answer meant for another run
  // (a pong of an earlier pairing still winding down) is never taken for one of ours.
  std::mt19937_64 rng(std::random_device{}());
  const std::uint64_t first_probe = (rng() & 0xffff'ffffULL) << 24;
  std::uint64_t base = 0;  // the first measured cycle's sequence number, set after discovery
  const std::uint64_t total = static_cast<std::uint64_t>(o.warmup + o.cycles);

  Measurement m;
  m.ping_middleware = std::string(bus::ToString(p.middleware()));
  m.period_ns = o.period_ns;
  m.budget_ns = budget;
  m.cycles.resize(static_cast<std::size_t>(o.cycles));
  std::vector<Cycle> warm(static_cast<std::size_t>(o.warmup));
  auto cycle_of = [&](std::uint64_t seq) -> Cycle* {
    if (seq < base || seq >= base + total) return nullptr;
    const auto i = static_cast<std::size_t>(seq - base);
    return i < warm.size() ? &warm[i] : &m.cycles[i - warm.size()];
  };

  bus::State s;
  s.bicycle_id = o.bicycle_id;
  s.source_id = static_cast<std::uint32_t>(rng());
  s.model_name = "bench";
  s.speed = 1.7;
  bus::Command c;
  auto take_answers = [&](std::uint64_t* answered_now) {
    while (commands->Take(c)) {
      const std::int64_t now = bus::MonotonicNowNs();
      if (c.bicycle_id != o.bicycle_id) continue;
      Cycle* cy = cycle_of(c.state_sequence_number);
      if (cy == nullptr) continue;
      if (cy->answered_ns >= 0) {
        ++m.duplicates;
        continue;
      }
      cy->answered_ns = now;
      if (answered_now != nullptr) *answered_now = c.state_sequence_number;
    }
  };

  // Discovery: probe every 10 ms until one comes back. Probes count up to the base (like a
  // plant's sequence, so a monitor listening sees no restart), and are never measured.
  const std::int64_t t0 = bus::MonotonicNowNs();
  const std::int64_t give_up = t0 + static_cast<std::int64_t>(o.discovery_timeout_s * 1e9);
  bool found = false;
  std::uint64_t probe = first_probe;
  for (; !found && bus::MonotonicNowNs() < give_up; ++probe) {
    s.sequence_number = probe;
    s.sample_time_ns = bus::MonotonicNowNs();
    if (!states->Write(s)) ++m.writes_dropped;
    if (commands->Wait(std::chrono::milliseconds(10))) {
      while (commands->Take(c)) {
        if (c.bicycle_id == o.bicycle_id && c.state_sequence_number >= first_probe &&
            c.state_sequence_number <= probe) {
          found = true;
        }
      }
    }
  }
  if (!found) {
    throw std::runtime_error("no pong answered within " + std::to_string(o.discovery_timeout_s) +
                             " s on domain " + std::to_string(p.options().domain_id) +
                             " (is a pong running on the same domain and network?)");
  }
  // The measured cycles continue the probes' sequence (no gap for a listening monitor).
  base = probe;
  m.discovery_s = static_cast<double>(bus::MonotonicNowNs() - t0) / 1e9;
  if (progress != nullptr) {
    progress->total = o.cycles;
    progress->discovering = false;
  }

  // The loop: wake at start + k·period, send, wait for the answer until the next wake.
  const std::int64_t start = bus::MonotonicNowNs() + o.period_ns;
  for (std::uint64_t k = 0; k < total; ++k) {
    Cycle* cy = cycle_of(base + k);
    cy->scheduled_ns = start + static_cast<std::int64_t>(k) * o.period_ns;
    if (bus::MonotonicNowNs() >= cy->scheduled_ns + o.period_ns) {
      // A stall made the loop overrun this whole period: skip it (a miss) instead of
      // sending a burst of states to catch up.
      cy->skipped = true;
      if (progress != nullptr && k >= warm.size()) {
        progress->done.store(static_cast<int>(k - warm.size() + 1), std::memory_order_relaxed);
        progress->misses.fetch_add(1, std::memory_order_relaxed);
      }
      continue;
    }
    SleepUntil(cy->scheduled_ns);
    cy->woke_ns = bus::MonotonicNowNs();
    s.sequence_number = base + k;
    s.sample_time_ns = bus::MonotonicNowNs();
    cy->sent_ns = s.sample_time_ns;
    if (!states->Write(s)) ++m.writes_dropped;  // and the cycle is lost: no answer comes
    const std::int64_t next = cy->scheduled_ns + o.period_ns;
    std::uint64_t answered = 0;
    while (cy->answered_ns < 0) {
      const std::int64_t left = next - bus::MonotonicNowNs();
      if (left <= 0) break;
      if (commands->Wait(std::chrono::nanoseconds(left))) take_answers(&answered);
    }
    if (progress != nullptr && k >= warm.size()) {
      progress->done.store(static_cast<int>(k - warm.size() + 1), std::memory_order_relaxed);
      if (cy->answered_ns >= 0) {
        const std::int64_t lat = cy->answered_ns - cy->sent_ns;
        progress->last_latency_ns.store(lat, std::memory_order_relaxed);
        if (lat > progress->max_latency_ns.load(std::memory_order_relaxed)) {
          progress->max_latency_ns.store(lat, std::memory_order_relaxed);
        }
        if (lat > budget) progress->misses.fetch_add(1, std::memory_order_relaxed);
      } else {
        progress->misses.fetch_add(1, std::memory_order_relaxed);
      }
    }
    if (process::ShutdownRequested()) {
      m.cycles.resize(k >= warm.size() ? k - warm.size() + 1 : 0);
      break;
    }
  }
  // Late answers to the last cycles: one more period to arrive.
  const std::int64_t tail = bus::MonotonicNowNs() + o.period_ns;
  while (bus::MonotonicNowNs() < tail) {
    if (commands->Wait(std::chrono::nanoseconds(tail - bus::MonotonicNowNs()))) take_answers(nullptr);
  }
  return m;
}

int RunPong(bus::Participant& p, double duration_s) {
  auto states = p.CreateReader<bus::State>();
  auto commands = p.CreateWriter<bus::Command>();
  process::InstallShutdownHandlers();
  const std::uint32_t source = process::ProcessSourceId();
  const std::int64_t end =
      duration_s > 0 ? bus::MonotonicNowNs() + static_cast<std::int64_t>(duration_s * 1e9) : INT64_MAX;
  bus::State s;
  bus::Command c;
  c.source_id = source;
  c.schedule_id = "bench-pong";
  std::uint64_t dropped = 0;
  while (!process::ShutdownRequested() && bus::MonotonicNowNs() < end) {
    if (!states->Wait(std::chrono::milliseconds(100))) continue;
    while (states->Take(s)) {
      const std::int64_t got = bus::MonotonicNowNs();
      c.bicycle_id = s.bicycle_id;
      c.state_sequence_number = s.sequence_number;
      c.state_sample_time_ns = s.sample_time_ns;
      c.sent_time_ns = bus::MonotonicNowNs();
      c.compute_time_ns = c.sent_time_ns - got;
      if (!commands->Write(c)) ++dropped;
    }
  }
  if (dropped > 0) std::cerr << "pong: " << dropped << " answers refused by the middleware\n";
  return 0;
}

}  // namespace riderless::bench
