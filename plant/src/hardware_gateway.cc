#include "riderless/plant/hardware_gateway.h"

#include "riderless/board/clock.h"

#include <termios.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace riderless::plant {
namespace {

using board::MonotonicNs;

void SleepUntil(std::int64_t ns) {
  const timespec ts = board::ToTimespec(ns);
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What the estimator rests on at the end: its mode, the accelerometer's offset and use,
// its own uncertainty of the roll and the bias.
nlohmann::json EstimatorJson(const StateEstimator& e) {
  const bool kalman = e.config().mode == StateEstimatorConfig::Mode::kKalman;
  return {{"mode", kalman ? "kalman" : "integrate"},
          {"gyro_bias_rad_s", e.estimate().gyro_bias},
          {"accel_offset_m_s2", e.accel_offset()},
          {"accel_used", e.accel_used()},
          {"accel_gated", e.accel_gated()},
          {"phi_sigma_rad", e.estimate().phi_sigma},
          {"bias_sigma_rad_s", e.estimate().bias_sigma}};
}

}  // namespace

std::uint64_t LinkCounters::errors() const {
  std::uint64_t sum = oversized;
  for (const auto n : decode_errors) sum += n;
  return sum;
}

HardwareGateway::HardwareGateway(GatewayConfig config)
    : c_(std::move(config)), name_("board:" + c_.device), estimator_(c_.estimator) {
  board::BaudConstant(c_.baud);  // throws for a rate Linux does not have
  const double servo_max = c_.estimator.calibration.CurrentToTorque(board::kMaxMotorCurrentMa);
  if (!(c_.torque_limit > 0 && c_.torque_limit <= servo_max + 1e-12)) {
    throw std::invalid_argument("torque limit " + std::to_string(c_.torque_limit) +
                                " N·m; expected (0, " + std::to_string(servo_max) +
                                "] N·m, the board's servo current limit");
  }
  if (c_.link_timeout_periods < 2) {
    throw std::invalid_argument("link timeout: expected at least 2 periods");
  }
}

bool HardwareGateway::SendFrame(const board::Message& m) {
  std::array<std::uint8_t, board::kMaxEncoded> buf{};
  const std::size_t n = board::Encode(m, buf);
  return port_.Write(std::span<const std::uint8_t>(buf.data(), n));
}

void HardwareGateway::TryReopen(std::int64_t now) {
  if (now < next_reopen_ns_) return;
  next_reopen_ns_ = now + static_cast<std::int64_t>(c_.reconnect_interval_s * 1e9);
  if (port_.Open(c_.device, c_.baud)) {
    splitter_.Reset();
  } else {
    error_ = port_.error();
  }
}

void HardwareGateway::OnFrame(std::span<const std::uint8_t> bytes, std::int64_t now) {
  const board::Decoded d = board::DecodeFrame(bytes);
  if (d.error != board::DecodeError::kNone) {
    ++n_.decode_errors[static_cast<int>(d.error)];
    return;
  }
  const auto* f = std::get_if<board::SensorFrame>(&d.message);
  if (f == nullptr) {  // a host frame echoed back, or a board that speaks out of turn
    ++n_.decode_errors[static_cast<int>(board::DecodeError::kType)];
    return;
  }
  TakeFrame(*f, now);
}

void HardwareGateway::TakeFrame(const board::SensorFrame& f, std::int64_t now) {
  const std::int64_t period_ns = static_cast<std::int64_t>(period() * 1e9 + 0.5);
  const bool was_lost = state_.link_lost;
  if (have_frame_ && drained_) {
    // The frames we chose not to read (Drain) are neither lost nor late.
    drained_ = false;
  } else if (have_frame_) {
    const auto gap = static_cast<std::uint16_t>(f.sequence - frame_.sequence);
    // A repeat or an old frame is nothing new, unless the link was lost: then it may be a
    // board that restarted its sequence.
    if ((gap == 0 || gap > 0x8000) && !was_lost) return;
    if (gap > 1 && gap <= 0x8000) n_.lost_frames += gap - 1u;
    if (gap == 1 && !was_lost && now - last_arrival_ns_ > period_ns * 3 / 2) ++n_.late_frames;
  }
  if (new_frame_) ++n_.stale_frames;  // the one before it was never acted on
  const std::uint64_t previous_period = state_.period;
  PlantState s = estimator_.Update(f);
  if (start_pending_) {
    start_pending_ = false;
    run_start_period_ = s.period;
    run_start_t_ = s.t;
  }
  s.period = s.period - std::min(s.period, run_start_period_) + period_offset_;
  s.t -= run_start_t_;
  if (was_lost) {
    ++n_.reconnects;
    // The State's sequence never goes back, on this frame or the ones after it: a controller
    // takes a lower sequence number for an old sample and answers none of them (a link lost
    // right after READY, on a noisy line, left the run without a command for good).
    if (s.period <= previous_period) {
      period_offset_ += previous_period + 1 - s.period;
      s.period = previous_period + 1;
    }
  }
  if (c_.speed_profile != nullptr) s.v = c_.speed_profile->At(std::max(0.0, s.t));
  s.fallen = std::abs(s.phi) >= c_.fall_angle;
  if ((f.status & (board::status::kGyroFault | board::status::kSteerPotFault)) != 0) {
    // The board says a sensor is broken: no measurement to act on (the controller fails safe).
    ++n_.sensor_fault_frames;
    s.phi = s.delta = s.phi_dot = s.delta_dot = kNaN;
    s.fallen = false;
  }
  s.link_errors = n_.errors() + n_.lost_frames;
  state_ = s;
  if (rtt_pending_ && f.last_command_sequence == last_command_seq_) {
    rtt_pending_ = false;
    rtt_.Record((static_cast<std::int64_t>(f.command_delay_us) - last_host_delay_us_) * 1000);
    board_loop_.Record(static_cast<std::int64_t>(f.command_delay_us) * 1000);
  }
  if ((f.status & board::status::kWatchdog) != 0) ++n_.watchdog_frames;
  n_.board_rx_errors = f.rx_errors;
  ++n_.frames;
  frame_ = f;
  have_frame_ = true;
  new_frame_ = true;
  last_arrival_ns_ = period_start_ns_ = now;
}

bool HardwareGateway::ReadFrames(std::int64_t until_ns) {
  new_frame_ = false;
  std::array<std::uint8_t, 256> buf{};
  for (;;) {
    std::int64_t now = MonotonicNs();
    if (port_.is_open()) {
      const std::size_t n = port_.Read(buf);
      if (n > 0) {
        splitter_.Feed(std::span<const std::uint8_t>(buf.data(), n),
                       [&](std::span<const std::uint8_t> f) { OnFrame(f, now); });
        n_.oversized = splitter_.oversized();
        continue;  // drain: the newest frame is the one to act on
      }
      if (port_.hung_up()) {
        port_.Close();
        splitter_.Reset();
        error_ = c_.device + ": the device went away";
        next_reopen_ns_ = now + static_cast<std::int64_t>(c_.reconnect_interval_s * 1e9);
        if (!new_frame_) LoseLink(now);
      }
    }
    if (new_frame_) return true;
    if (now >= until_ns) return false;
    if (!port_.is_open()) {
      TryReopen(now);
      if (!port_.is_open()) SleepUntil(std::min(until_ns, next_reopen_ns_));
      continue;
    }
    port_.WaitReadable(until_ns - now);
  }
}

void HardwareGateway::LoseLink(std::int64_t now) {
  if (state_.link_lost || !have_frame_) return;
  ++n_.link_losses;
  state_.link_lost = true;
  state_.link_errors = n_.errors() + n_.lost_frames;
  state_.phi = state_.delta = state_.phi_dot = state_.delta_dot = state_.v = kNaN;
  period_start_ns_ = now;
}

CommandStatus HardwareGateway::write(double u) {
  u_cmd_ = u;
  written_ = true;
  if (!std::isfinite(u) || std::abs(u) > c_.plausible_torque) {
    status_ = CommandStatus::kRejected;  // nothing goes out: the board holds, then zeroes
    return status_;
  }
  const double clamped = std::clamp(u, -c_.torque_limit, c_.torque_limit);
  saturated_ = clamped != u;
  status_ = saturated_ ? CommandStatus::kSaturated : CommandStatus::kApplied;
  u_applied_ = clamped;
  if (state_.link_lost || !port_.is_open() || !have_frame_) {
    ++n_.commands_unsent;
    return status_;
  }
  const std::int64_t since = MonotonicNs() - last_arrival_ns_;
  if (since > static_cast<std::int64_t>(period() * 1e9)) {
    ++n_.commands_too_old;  // its frame is over a period old: the board has a newer one
    return status_;
  }
  const auto ma = static_cast<std::int16_t>(std::clamp<long>(
      std::lround(c_.estimator.calibration.TorqueToCurrentMa(clamped)), -board::kMaxMotorCurrentMa,
      board::kMaxMotorCurrentMa));
  board::CommandFrame cmd;
  cmd.version = frame_.version;  // a board is answered in its own version
  cmd.sequence = ++host_seq_;
  cmd.answers_sequence = frame_.sequence;
  cmd.motor_current_ma = ma;
  cmd.host_delay_us = static_cast<std::uint16_t>(std::min<std::int64_t>(65535, since / 1000));
  if (SendFrame(cmd)) {
    ++n_.commands_sent;
    last_command_seq_ = cmd.sequence;
    last_host_delay_us_ = cmd.host_delay_us;
    rtt_pending_ = true;
  } else {
    ++n_.commands_unsent;
  }
  return status_;
}

void HardwareGateway::advance() {
  if (state_.fallen) return;
  last_.period = state_.period;
  last_.t = state_.t;
  last_.x[0] = state_.phi;
  last_.x[1] = state_.delta;
  last_.x[2] = state_.phi_dot;
  last_.x[3] = state_.delta_dot;
  last_.v = state_.v;
  last_.u_cmd = written_ ? u_cmd_ : kNaN;
  last_.t_phi = kNaN;  // no one measures the roll disturbance
  last_.saturated = written_ && saturated_;
  last_.status = status_;
  // The bias the estimator tracks (its truth is the board's own secret: NaN).
  last_.gyro_bias_estimate = estimator_.state_estimator().estimate().gyro_bias;
  written_ = false;
  const std::int64_t period_ns = static_cast<std::int64_t>(period() * 1e9 + 0.5);
  if (!state_.link_lost) {
    if (!ReadFrames(last_arrival_ns_ + c_.link_timeout_periods * period_ns)) LoseLink(MonotonicNs());
  } else if (!ReadFrames(period_start_ns_ + period_ns)) {
    // Still no board: a period on this host's clock, still saying so.
    period_start_ns_ += period_ns;
    ++state_.period;
    state_.t += period();
  }
  // What the board says it held (after its limit and watchdog), else what we asked for.
  last_.u_applied = state_.link_lost ? 0.0 : c_.estimator.calibration.CurrentToTorque(frame_.motor_current_ma);
  last_.phi_end = state_.phi;
}

bool HardwareGateway::Connect(std::int64_t timeout_ns) {
  const std::int64_t end = MonotonicNs() + timeout_ns;
  next_reopen_ns_ = 0;
  while (MonotonicNs() < end) {
    if (ReadFrames(end)) {
      error_.clear();
      return true;
    }
  }
  if (port_.is_open()) {
    error_ = c_.device + ": no valid frame within " + std::to_string(timeout_ns / 1'000'000'000) +
             " s (" + std::to_string(n_.errors()) +
             " undecodable; is the board on, and at " + std::to_string(c_.baud) + " baud?)";
  }
  return false;
}

void HardwareGateway::SendHeartbeat(bool ready) {
  if (!port_.is_open()) return;
  board::HeartbeatFrame h;
  if (have_frame_) h.version = frame_.version;
  h.sequence = ++host_seq_;
  h.flags = ready ? board::heartbeat::kReady : 0;
  if (SendFrame(h)) ++n_.heartbeats;
}

void HardwareGateway::Drain() {
  if (port_.is_open()) ::tcflush(port_.fd(), TCIFLUSH);
  splitter_.Reset();
  // The line was not read meanwhile on purpose (the bus handshake lasts half a second): the
  // link's timeout starts again now, and the sequence gap to the next frame is no loss.
  drained_ = have_frame_;
  last_arrival_ns_ = MonotonicNs();
}

void HardwareGateway::StartRun() {
  start_pending_ = true;
  // The run counts its periods from 0, lost ones too (before its first frame, if need be).
  state_.period = 0;
  period_offset_ = 0;
}

nlohmann::json HardwareGateway::ToJson() const {
  nlohmann::json errors;
  for (int k = 1; k < 7; ++k) {
    errors[std::string(board::ToString(static_cast<board::DecodeError>(k)))] = n_.decode_errors[k];
  }
  errors["oversized"] = n_.oversized;
  const double byte_us = 10.0e6 / c_.baud;
  return {{"device", c_.device},
          {"baud", c_.baud},
          {"frames", n_.frames},
          {"errors", errors},
          {"errors_total", n_.errors()},
          {"lost_frames", n_.lost_frames},
          {"late_frames", n_.late_frames},
          {"stale_frames", n_.stale_frames},
          {"link_losses", n_.link_losses},
          {"reconnects", n_.reconnects},
          {"commands_sent", n_.commands_sent},
          {"commands_unsent", n_.commands_unsent},
          {"commands_too_old", n_.commands_too_old},
          {"heartbeats", n_.heartbeats},
          {"watchdog_frames", n_.watchdog_frames},
          {"sensor_fault_frames", n_.sensor_fault_frames},
          {"board_rx_errors", n_.board_rx_errors},
          {"gyro_bias_rad_s", estimator_.gyro_bias()},
          {"pendulum_roll_rad", estimator_.pendulum_roll()},
          {"protocol_version", have_frame_ ? frame_.version : 0},
          {"estimator", EstimatorJson(estimator_.state_estimator())},
          {"wire_us", {{"sensor_frame", byte_us * board::WireSize(board::FrameType::kSensor, frame_.version)},
                       {"command_frame", byte_us * board::WireSize(board::FrameType::kCommand, frame_.version)}}},
          {"serial_round_trip_us", rtt_.ToJson()},
          {"board_loop_us", board_loop_.ToJson()}};
}

}  // namespace riderless::plant
