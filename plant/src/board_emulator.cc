#include "board_emulator.h"

#include <poll.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "board_sensors.h"
#include "pty_link.h"
#include "riderless/board/clock.h"
#include "riderless/board/protocol.h"
#include "riderless/process/shutdown.h"

namespace riderless::plant {
namespace {

using board::MonotonicNs;

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

}  // namespace

// The firmware's state and its event loop. Times are CLOCK_MONOTONIC ns (the board's clock).
struct BoardEmulator::Impl {
  enum class Phase { kHeld, kRunning, kOver };

  Impl(BicycleSimulator& s, const SensorConfig& noise, const EmulatorOptions& o,
       const board::Calibration& c)
      : sim(s), opt(o), cal(c), sensors(c, noise), link(o.link, o.baud), rng(o.seed ^ 0x5eed),
        period_ns(static_cast<std::int64_t>(c.period_s * 1e9 + 0.5)),
        byte_ns(10.0e9 / o.baud), x0(s.x()) {}

  BicycleSimulator& sim;
  const EmulatorOptions& opt;
  board::Calibration cal;
  BoardSensors sensors;
  PtyLink link;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> uniform{0.0, 1.0};
  const std::int64_t period_ns;
  const double byte_ns;  // 8N1: ten bit times per byte
  const model::Vector4 x0;

  Phase phase = Phase::kHeld;
  std::int64_t boot_ns = 0, next_sample_ns = 0, ready_ns = kNever, release_ns = kNever;
  std::int64_t over_ns = kNever;
  std::uint16_t sequence = 0;           // of the last SENSOR frame sampled
  std::int64_t last_sample_ns = 0;
  bool sampled_any = false;

  // The motor and its watchdog.
  std::int16_t current_ma = 0;
  std::int64_t period_start_ns = 0;  // of the period the bicycle is in (the last sample)
  std::int64_t last_valid_ns = 0;  // 0: no valid host frame yet
  bool tripped = false;
  std::uint16_t last_command_seq = 0, command_delay_us = 0;
  std::uint16_t pending_status = 0;  // bits for the next frame (stale command, rx error)

  // In flight: the next SENSOR frame's bytes, host frames until their bytes have arrived.
  std::array<std::uint8_t, board::kMaxEncoded> tx{};
  std::size_t tx_n = 0;
  std::int64_t tx_at = kNever;
  struct Arrival {
    std::int64_t at;
    board::Decoded frame;
  };
  std::vector<Arrival> rx;  // reserved; a handful at most
  board::FrameSplitter splitter;

  // Counters for the summary.
  std::uint64_t frames_sent = 0, frames_dropped = 0, frames_unsent = 0, bytes_corrupted = 0;
  std::uint64_t commands_applied = 0, heartbeats = 0, stale_commands = 0, rx_errors = 0;
  std::uint64_t rx_by_kind[8] = {};
  std::uint64_t watchdog_trips = 0, baud_mismatch_frames = 0, unplugs = 0, stalls = 0;
  nlohmann::json trips = nlohmann::json::array();
  double phi_max_abs = 0;

  double RunTime(std::int64_t now) const {
    return release_ns == kNever ? -1.0 : static_cast<double>(now - release_ns) * 1e-9;
  }
  bool Stalled(std::int64_t now) const {
    const double t = RunTime(now);
    return opt.stall_at_s >= 0 && t >= opt.stall_at_s && t < opt.stall_at_s + opt.stall_ms * 1e-3;
  }
  bool Unplugged(std::int64_t now) const {
    const double t = RunTime(now);
    return opt.unplug_at_s >= 0 && t >= opt.unplug_at_s &&
           t < opt.unplug_at_s + opt.unplug_ms * 1e-3;
  }

  // The motor's current changes now: the bicycle feels the new torque from this instant of
  // its period on, the previous one until then (the simulator splits its hold exactly there).
  void SetCurrent(std::int16_t ma, std::int64_t now) {
    current_ma = ma;
    if (phase == Phase::kRunning) {
      sim.write_at(cal.CurrentToTorque(ma), static_cast<double>(now - period_start_ns) * 1e-9);
    }
  }

  // Host frames whose bytes were all in by `until`, applied at their arrival.
  void ApplyArrived(std::int64_t until) {
    for (std::size_t i = 0; i < rx.size();) {
      if (rx[i].at <= until) {
        Apply(rx[i].frame, rx[i].at);
        rx.erase(rx.begin() + static_cast<long>(i));
      } else {
        ++i;
      }
    }
  }

  // A byte as the other end's UART sees it: a bit flipped now and then; at the wrong baud
  // rate, nothing of what was sent.
  std::uint8_t Noisy(std::uint8_t b, bool baud_ok) {
    if (!baud_ok) return static_cast<std::uint8_t>(rng());
    if (opt.corrupt_rate > 0 && uniform(rng) < opt.corrupt_rate) {
      ++bytes_corrupted;
      return static_cast<std::uint8_t>(b ^ (1u << (rng() % 8)));
    }
    return b;
  }

  void Watchdog(std::int64_t now) {
    if (tripped || last_valid_ns == 0 || now < last_valid_ns + 2 * period_ns) return;
    tripped = true;
    SetCurrent(0, now);
    ++watchdog_trips;
    if (trips.size() < 50) {
      trips.push_back({{"t_ns", now},
                       {"run_t_s", RunTime(now)},
                       {"after_last_valid_ms", static_cast<double>(now - last_valid_ns) / 1e6}});
    }
  }

  void Apply(const board::Decoded& d, std::int64_t now) {
    if (d.error != board::DecodeError::kNone) {
      ++rx_errors;
      ++rx_by_kind[static_cast<int>(d.error)];
      pending_status |= board::status::kRxError;
      return;
    }
    if (const auto* c = std::get_if<board::CommandFrame>(&d.message)) {
      // Only a command for the latest frame: never a torque older than one period.
      if (!sampled_any || c->answers_sequence != sequence) {
        ++stale_commands;
        pending_status |= board::status::kStaleCommand;
        return;
      }
      SetCurrent(c->motor_current_ma, now);
      last_command_seq = c->sequence;
      command_delay_us = static_cast<std::uint16_t>(
          std::min<std::int64_t>(65535, (now - last_sample_ns) / 1000));
      ++commands_applied;
    } else if (const auto* h = std::get_if<board::HeartbeatFrame>(&d.message)) {
      SetCurrent(0, now);
      ++heartbeats;
      if ((h->flags & board::heartbeat::kReady) != 0 && ready_ns == kNever) ready_ns = now;
    } else {
      ++rx_errors;  // a SENSOR frame from the host: not a host frame
      ++rx_by_kind[static_cast<int>(board::DecodeError::kType)];
      pending_status |= board::status::kRxError;
      return;
    }
    last_valid_ns = now;
    tripped = false;
  }

  void ReadHost(std::int64_t now) {
    std::array<std::uint8_t, 512> buf{};
    const std::size_t n = link.Read(buf);
    if (n == 0) return;
    const bool baud_ok = link.BaudMatches();
    for (std::size_t i = 0; i < n; ++i) buf[i] = Noisy(buf[i], baud_ok);
    splitter.Feed(std::span<const std::uint8_t>(buf.data(), n), [&](std::span<const std::uint8_t> f) {
      // The frame's last byte is in once its bytes have crossed the wire.
      const auto wire = static_cast<std::int64_t>(static_cast<double>(f.size() + 1) * byte_ns);
      board::Decoded d = board::DecodeFrame(f);
      // A board speaks one version: a host frame of another is refused as the rule says.
      const int version = std::visit([](const auto& m) { return static_cast<int>(m.version); }, d.message);
      if (d.error == board::DecodeError::kNone && version != opt.protocol) d.error = board::DecodeError::kVersion;
      if (rx.size() < rx.capacity()) rx.push_back({now + wire, d});
    });
  }

  void Step(std::int64_t now);
  void Sample(std::int64_t now);
  void Send(std::int64_t now);
  nlohmann::json Summary(std::int64_t now) const;
};

// The period boundary: the bicycle moves over the period just ended (under each torque the
// motor had from the instant it had it: the one held from the last period until a command
// arrived, that command's after), then the next frame is sampled.
void BoardEmulator::Impl::Step(std::int64_t now) {
  if (phase == Phase::kRunning) {
    sim.advance();
    phi_max_abs = std::max(phi_max_abs, std::abs(sim.x()(0)));
    if (sim.fallen() || sim.t() >= opt.duration_s - 1e-9) {
      phase = Phase::kOver;
      over_ns = now;
    }
  } else if (phase == Phase::kHeld && ready_ns != kNever &&
             now >= ready_ns + static_cast<std::int64_t>(opt.hold_s * 1e9)) {
    phase = Phase::kRunning;
    release_ns = now;
    sensors.Release(static_cast<double>(now - boot_ns) * 1e-9, sim.v());
    sim.write(cal.CurrentToTorque(current_ma));  // what the motor holds as the run starts
  }
  period_start_ns = now;
  if (Stalled(now)) {
    if (!Stalled(now - period_ns)) ++stalls;
    return;  // the firmware is stuck: no sampling, no frame (the bicycle rolls on regardless)
  }
  Sample(now);
}

void BoardEmulator::Impl::Sample(std::int64_t now) {
  const double board_t = static_cast<double>(now - boot_ns) * 1e-9;
  const bool rolling = phase != Phase::kHeld;
  TrueMotion held;
  held.x = x0;
  board::SensorFrame f = sensors.Sample(board_t, rolling ? sim.motion() : held,
                                        static_cast<std::uint8_t>(opt.protocol));
  f.sequence = ++sequence;
  f.board_time_us = static_cast<std::uint32_t>(static_cast<std::uint64_t>(now - boot_ns) / 1000);
  f.motor_current_ma = current_ma;
  f.status |= pending_status | board::status::kEmulated;
  if (tripped) f.status |= board::status::kWatchdog;
  if (phase == Phase::kOver) f.status |= board::status::kRunOver;
  f.last_command_sequence = last_command_seq;
  f.command_delay_us = command_delay_us;
  f.rx_errors = static_cast<std::uint16_t>(rx_errors);
  pending_status = 0;
  last_sample_ns = now;
  sampled_any = true;
  if (opt.drop_rate > 0 && uniform(rng) < opt.drop_rate) {
    ++frames_dropped;
    return;
  }
  tx_n = board::Encode(f, tx);
  tx_at = now + static_cast<std::int64_t>(static_cast<double>(tx_n) * byte_ns);
}

void BoardEmulator::Impl::Send(std::int64_t now) {
  tx_at = kNever;
  if (!link.plugged()) {
    ++frames_unsent;
    return;
  }
  const bool baud_ok = link.BaudMatches();
  if (!baud_ok) ++baud_mismatch_frames;
  for (std::size_t i = 0; i < tx_n; ++i) tx[i] = Noisy(tx[i], baud_ok);
  if (link.Write(std::span<const std::uint8_t>(tx.data(), tx_n))) {
    ++frames_sent;
  } else {
    ++frames_unsent;  // nobody reading: the pty's buffer is full
  }
  (void)now;
}

nlohmann::json BoardEmulator::Impl::Summary(std::int64_t now) const {
  nlohmann::json by_kind;
  for (int k = 1; k < 7; ++k) by_kind[std::string(board::ToString(static_cast<board::DecodeError>(k)))] = rx_by_kind[k];
  return {{"released", release_ns != kNever},
          {"fallen", sim.fallen()},
          {"t_end", sim.t()},
          {"phi_final_rad", sim.x()(0)},
          {"phi_final_deg", sim.x()(0) * 180 / M_PI},
          {"phi_max_abs_rad", phi_max_abs},
          {"frames_sent", frames_sent},
          {"frames_dropped", frames_dropped},
          {"frames_unsent", frames_unsent},
          {"bytes_corrupted", bytes_corrupted},
          {"commands_applied", commands_applied},
          {"heartbeats", heartbeats},
          {"stale_commands", stale_commands},
          {"rx_errors", rx_errors},
          {"rx_errors_by_kind", by_kind},
          {"watchdog_trips", watchdog_trips},
          {"watchdog", trips},
          {"baud", opt.baud},
          {"baud_mismatch_frames", baud_mismatch_frames},
          {"stalls", stalls},
          {"unplugs", unplugs},
          {"boot_ns", boot_ns},
          {"release_ns", release_ns == kNever ? 0 : release_ns},
          {"wall_s", static_cast<double>(now - boot_ns) * 1e-9}};
}

BoardEmulator::BoardEmulator(BicycleSimulator& sim, const SensorConfig& noise,
                             const EmulatorOptions& options, const board::Calibration& calibration)
    : sim_(sim), noise_(noise), o_(options), cal_(calibration) {
  if (sim.config().sensors.enabled) {
    throw std::invalid_argument("BoardEmulator: the simulator's own sensor chain must be off");
  }
  for (const double p : {o_.corrupt_rate, o_.drop_rate}) {
    if (!(p >= 0 && p <= 1)) throw std::invalid_argument("fault rates are probabilities in [0, 1]");
  }
}

nlohmann::json BoardEmulator::Run() {
  Impl b(sim_, noise_, o_, cal_);
  b.rx.reserve(16);
  b.link.Plug();
  b.boot_ns = b.next_sample_ns = b.period_start_ns = MonotonicNs();
  bool unplugged = false;
  for (;;) {
    const std::int64_t now = MonotonicNs();
    if (process::ShutdownRequested()) break;
    if (b.phase == Impl::Phase::kOver && now >= b.over_ns + static_cast<std::int64_t>(o_.linger_s * 1e9)) break;
    if (b.ready_ns == kNever && now - b.boot_ns > static_cast<std::int64_t>(o_.wait_host_s * 1e9)) {
      break;  // no host: the summary says so ("released": false)
    }
    // The cable.
    if (b.Unplugged(now) != unplugged) {
      unplugged = !unplugged;
      if (unplugged) {
        b.link.Unplug();
        ++b.unplugs;
      } else {
        b.link.Plug();
        b.splitter.Reset();
      }
    }
    // Host frames whose bytes are all in: those in before the period's end act in it, the
    // rest after the boundary, in the next.
    b.ApplyArrived(std::min(now, b.next_sample_ns - 1));
    b.Watchdog(now);
    if (now >= b.tx_at) b.Send(now);
    if (now >= b.next_sample_ns) {
      b.Step(b.next_sample_ns);
      b.next_sample_ns += b.period_ns;
      if (b.next_sample_ns <= now) b.next_sample_ns = now + b.period_ns;  // stalled machine: no burst
    }
    b.ApplyArrived(now);
    // Sleep until the next event, or bytes from the host (none read while stalled).
    std::int64_t until = std::min({b.next_sample_ns, b.tx_at,
                                   b.tripped || b.last_valid_ns == 0 ? kNever : b.last_valid_ns + 2 * b.period_ns});
    for (const auto& a : b.rx) until = std::min(until, a.at);
    until = std::min(until, now + 5'000'000);  // the cable and the shutdown flag
    const std::int64_t wait = std::max<std::int64_t>(0, until - MonotonicNs());
    pollfd p{b.link.plugged() && !b.Stalled(now) ? b.link.fd() : -1, POLLIN, 0};
    const timespec ts = board::ToTimespec(wait);
    if (::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN) != 0) b.ReadHost(MonotonicNs());
  }
  return b.Summary(MonotonicNs());
}

}  // namespace riderless::plant
