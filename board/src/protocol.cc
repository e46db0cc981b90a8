#include "riderless/board/protocol.h"

#include <cstring>

namespace riderless::board {
namespace {

// Little-endian field access on a fixed buffer; the lengths are checked by the callers.
class Writer {
 public:
  explicit Writer(std::uint8_t* p) : p_(p) {}
  void U8(std::uint8_t v) { p_[n_++] = v; }
  void U16(std::uint16_t v) {
    U8(static_cast<std::uint8_t>(v));
    U8(static_cast<std::uint8_t>(v >> 8));
  }
  void I16(std::int16_t v) { U16(static_cast<std::uint16_t>(v)); }
  void U32(std::uint32_t v) {
    U16(static_cast<std::uint16_t>(v));
    U16(static_cast<std::uint16_t>(v >> 16));
  }
  std::size_t size() const { return n_; }

 private:
  std::uint8_t* p_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* p) : p_(p) {}
  std::uint8_t U8() { return p_[n_++]; }
  std::uint16_t U16() {
    const std::uint16_t lo = U8();
    return static_cast<std::uint16_t>(lo | (static_cast<std::uint16_t>(U8()) << 8));
  }
  std::int16_t I16() { return static_cast<std::int16_t>(U16()); }
  std::uint32_t U32() {
    const std::uint32_t lo = U16();
    return lo | (static_cast<std::uint32_t>(U16()) << 16);
  }

 private:
  const std::uint8_t* p_;
  std::size_t n_ = 0;
};

bool Speaks(std::uint8_t version) {
  return version >= kOldestProtocolVersion && version <= kProtocolVersion;
}

std::size_t PayloadSize(FrameType t, std::uint8_t version) {
  switch (t) {
    case FrameType::kSensor: return version >= 2 ? kSensorPayload : kSensorPayloadV1;
    case FrameType::kCommand: return kCommandPayload;
    case FrameType::kHeartbeat: return kHeartbeatPayload;
  }
  return 0;
}

FrameType TypeOf(const Message& m) {
  if (std::holds_alternative<SensorFrame>(m)) return FrameType::kSensor;
  if (std::holds_alternative<CommandFrame>(m)) return FrameType::kCommand;
  return FrameType::kHeartbeat;
}

void WritePayload(const Message& m, std::uint8_t version, Writer& w) {
  if (const auto* s = std::get_if<SensorFrame>(&m)) {
    w.U32(s->board_time_us);
    w.I16(s->gyro);
    w.U16(s->steer_adc);
    w.U16(s->pendulum_adc);
    w.U32(s->wheel_pulses);
    w.U32(s->pulse_period_us);
    w.U32(s->since_pulse_us);
    w.I16(s->motor_current_ma);
    w.U16(s->status);
    w.U16(s->last_command_sequence);
    w.U16(s->command_delay_us);
    w.U16(s->rx_errors);
    if (version >= 2) w.I16(s->accel_lat);
  } else if (const auto* c = std::get_if<CommandFrame>(&m)) {
    w.U16(c->answers_sequence);
    w.I16(c->motor_current_ma);
    w.U16(c->host_delay_us);
  } else {
    const auto& h = std::get<HeartbeatFrame>(m);
    w.U8(h.flags);
    w.U8(0);
  }
}

std::uint16_t SequenceOf(const Message& m) {
  return std::visit([](const auto& f) { return f.sequence; }, m);
}

std::uint8_t VersionOf(const Message& m) {
  const std::uint8_t v = std::visit([](const auto& f) { return f.version; }, m);
  return Speaks(v) ? v : kProtocolVersion;
}

}  // namespace

std::uint16_t Crc16(std::span<const std::uint8_t> bytes) {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= static_cast<std::uint16_t>(b) << 8;
    for (int i = 0; i < 8; ++i) {
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

std::size_t CobsEncode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t code_at = 0, n = 1;
  std::uint8_t code = 1;
  for (const std::uint8_t b : in) {
    if (b != 0) {
      out[n++] = b;
      ++code;
    }
    if (b == 0 || code == 0xFF) {
      out[code_at] = code;
      code_at = n++;
      code = 1;
    }
  }
  out[code_at] = code;
  return n;
}

long CobsDecode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t i = 0, n = 0;
  while (i < in.size()) {
    const std::uint8_t code = in[i++];
    if (code == 0) return -1;
    for (std::uint8_t k = 1; k < code; ++k) {
      if (i >= in.size() || in[i] == 0 || n >= out.size()) return -1;
      out[n++] = in[i++];
    }
    // A block shorter than 0xFF ends with an implied zero, unless it ends the frame.
    if (code != 0xFF && i < in.size()) {
      if (n >= out.size()) return -1;
      out[n++] = 0;
    }
  }
  return static_cast<long>(n);
}

std::size_t WireSize(FrameType type, std::uint8_t version) {
  const std::size_t decoded = kHeaderSize + PayloadSize(type, Speaks(version) ? version : kProtocolVersion) + kCrcSize;
  return decoded + decoded / 254 + 2;
}

std::size_t Encode(const Message& m, std::span<std::uint8_t, kMaxEncoded> out) {
  std::array<std::uint8_t, kMaxDecoded> raw{};
  Writer w(raw.data());
  const std::uint8_t version = VersionOf(m);
  w.U8(version);
  w.U8(static_cast<std::uint8_t>(TypeOf(m)));
  w.U16(SequenceOf(m));
  WritePayload(m, version, w);
  const std::uint16_t crc = Crc16(std::span<const std::uint8_t>(raw.data(), w.size()));
  w.U16(crc);
  const std::size_t n = CobsEncode(std::span<const std::uint8_t>(raw.data(), w.size()), out);
  out[n] = 0;
  return n + 1;
}

Decoded DecodeFrame(std::span<const std::uint8_t> encoded) {
  Decoded d;
  std::array<std::uint8_t, kMaxDecoded> raw{};
  if (encoded.size() > kMaxEncoded) {
    d.error = DecodeError::kLength;
    return d;
  }
  const long n = CobsDecode(encoded, raw);
  if (n < 0) {
    // Also a frame longer than any valid one: COBS refuses what does not fit.
    d.error = encoded.size() > kMaxDecoded ? DecodeError::kLength : DecodeError::kCobs;
    return d;
  }
  const auto size = static_cast<std::size_t>(n);
  if (size < kHeaderSize + kCrcSize) {
    d.error = DecodeError::kLength;
    return d;
  }
  const std::uint16_t crc = static_cast<std::uint16_t>(raw[size - 2] | (raw[size - 1] << 8));
  if (Crc16(std::span<const std::uint8_t>(raw.data(), size - kCrcSize)) != crc) {
    d.error = DecodeError::kCrc;
    return d;
  }
  Reader r(raw.data());
  const std::uint8_t version = r.U8();
  if (!Speaks(version)) {
    d.error = DecodeError::kVersion;
    return d;
  }
  const std::uint8_t type = r.U8();
  const std::uint16_t seq = r.U16();
  const auto expect = [&](std::size_t payload) { return size == kHeaderSize + payload + kCrcSize; };
  switch (static_cast<FrameType>(type)) {
    case FrameType::kSensor: {
      if (!expect(PayloadSize(FrameType::kSensor, version))) break;
      SensorFrame s;
      s.version = version;
      s.sequence = seq;
      s.board_time_us = r.U32();
      s.gyro = r.I16();
      s.steer_adc = r.U16();
      s.pendulum_adc = r.U16();
      s.wheel_pulses = r.U32();
      s.pulse_period_us = r.U32();
      s.since_pulse_us = r.U32();
      s.motor_current_ma = r.I16();
      s.status = r.U16();
      s.last_command_sequence = r.U16();
      s.command_delay_us = r.U16();
      s.rx_errors = r.U16();
      if (version >= 2) s.accel_lat = r.I16();
      const std::uint16_t known = version >= 2 ? status::kKnown : status::kKnownV1;
      const bool ok = s.steer_adc <= 4095 && s.pendulum_adc <= 4095 &&
                      (s.status & ~known) == 0 &&
                      s.motor_current_ma >= -kMaxMotorCurrentMa &&
                      s.motor_current_ma <= kMaxMotorCurrentMa;
      d.error = ok ? DecodeError::kNone : DecodeError::kRange;
      d.message = s;
      return d;
    }
    case FrameType::kCommand: {
      if (!expect(kCommandPayload)) break;
      CommandFrame c;
      c.version = version;
      c.sequence = seq;
      c.answers_sequence = r.U16();
      c.motor_current_ma = r.I16();
      c.host_delay_us = r.U16();
      const bool ok = c.motor_current_ma >= -kMaxMotorCurrentMa &&
                      c.motor_current_ma <= kMaxMotorCurrentMa;
      d.error = ok ? DecodeError::kNone : DecodeError::kRange;
      d.message = c;
      return d;
    }
    case FrameType::kHeartbeat: {
      if (!expect(kHeartbeatPayload)) break;
      HeartbeatFrame h;
      h.version = version;
      h.sequence = seq;
      h.flags = r.U8();
      const std::uint8_t reserved = r.U8();
      d.error = (h.flags & ~heartbeat::kReady) == 0 && reserved == 0 ? DecodeError::kNone
                                                                     : DecodeError::kRange;
      d.message = h;
      return d;
    }
    default:
      d.error = DecodeError::kType;
      return d;
  }
  d.error = DecodeError::kLength;
  return d;
}

std::string_view ToString(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "none";
    case DecodeError::kCobs: return "cobs";
    case DecodeError::kLength: return "length";
    case DecodeError::kCrc: return "crc";
    case DecodeError::kVersion: return "version";
    case DecodeError::kType: return "type";
    case DecodeError::kRange: return "range";
  }
  return "?";
}

}  // namespace riderless::board
