#pragma once

/// @file
/// The board link, versions 1 and 2 (board/PROTOCOL.md is the specification; this is its
/// codec). Version 2 adds the lateral accelerometer to SENSOR; every frame carries its
/// version, and a message says which version it is encoded in (a host answers each board in
/// the board's version).
/// Frames are COBS-encoded (delimiter 0x00) and carry a CRC-16/CCITT-FALSE; every multi-byte
/// field is little-endian. The codec is pure: Encode() and DecodeFrame() are functions of
/// their arguments alone, allocate nothing and never read past the span they are given, so
/// every byte off the wire can be fed to them (and a fuzzer can).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

namespace riderless::board {

/// The newest version (what frames are encoded in unless they say otherwise), and the oldest
/// this codec still speaks.
inline constexpr std::uint8_t kProtocolVersion = 2;
inline constexpr std::uint8_t kOldestProtocolVersion = 1;

enum class FrameType : std::uint8_t {
  kSensor = 0x01,     ///< board → host, once a period
  kCommand = 0x02,    ///< host → board: the motor current answering one sensor frame
  kHeartbeat = 0x03,  ///< host → board: alive, no torque to give (the motor holds zero)
};

/// SensorFrame::status bits.
namespace status {
inline constexpr std::uint16_t kWatchdog = 1u << 0;      ///< no valid host frame for 2 periods: motor zeroed
inline constexpr std::uint16_t kStaleCommand = 1u << 1;  ///< a command for an older frame was discarded
inline constexpr std::uint16_t kRxError = 1u << 2;       ///< a host frame was rejected since the last frame
inline constexpr std::uint16_t kGyroFault = 1u << 3;     ///< the gyro reading is not valid
inline constexpr std::uint16_t kSteerPotFault = 1u << 4; ///< the steer pot is outside its span
inline constexpr std::uint16_t kRunOver = 1u << 5;       ///< the board's run is over (stop button, emulator's end)
inline constexpr std::uint16_t kEmulated = 1u << 6;      ///< frames come from riderless-board-emulator
inline constexpr std::uint16_t kAccelFault = 1u << 7;    ///< version 2: the accelerometer reading is not valid
inline constexpr std::uint16_t kKnownV1 = (1u << 7) - 1; ///< bits version 1 defines
inline constexpr std::uint16_t kKnown = (1u << 8) - 1;   ///< bits version 2 defines
}  // namespace status

/// HeartbeatFrame::flags bits.
namespace heartbeat {
inline constexpr std::uint8_t kReady = 1u << 0;  ///< the host is ready to balance: release the bicycle
}  // namespace heartbeat

/// Board → host, every period: the raw readings at the period's start (PROTOCOL.md, "SENSOR").
struct SensorFrame {
  std::uint16_t sequence = 0;        ///< +1 per sensor frame, wraps
  std::uint32_t board_time_us = 0;   ///< board clock at the sampling, µs, wraps
  std::int16_t gyro = 0;             ///< roll rate, 0.01 °/s per count
  std::uint16_t steer_adc = 0;       ///< steer potentiometer, 12-bit ADC counts
  std::uint16_t pendulum_adc = 0;    ///< roll pendulum potentiometer, 12-bit ADC counts
  std::uint32_t wheel_pulses = 0;    ///< Hall pulses since board start, wraps
  std::uint32_t pulse_period_us = 0; ///< time between the last two pulses, µs (0: fewer than two)
  std::uint32_t since_pulse_us = 0;  ///< time from the last pulse to the sampling, µs (saturates)
  std::int16_t motor_current_ma = 0; ///< current setpoint in force at the sampling, mA
  std::uint16_t status = 0;          ///< status:: bits
  std::uint16_t last_command_sequence = 0;  ///< sequence of the last command applied
  std::uint16_t command_delay_us = 0;  ///< that command: sampling of its frame → its arrival, µs
  std::uint16_t rx_errors = 0;       ///< host frames rejected since board start, wraps
  /// Version 2: lateral specific force along the frame's y axis, 0.001 m/s² per count
  /// (±32.767 m/s², saturating), bias not removed. Not on the wire in version 1.
  std::int16_t accel_lat = 0;
  std::uint8_t version = kProtocolVersion;  ///< the version it is (or is to be) encoded in
};

/// Host → board: the motor current setpoint answering one sensor frame.
struct CommandFrame {
  std::uint16_t sequence = 0;          ///< +1 per host frame (commands and heartbeats), wraps
  std::uint16_t answers_sequence = 0;  ///< the SensorFrame.sequence this answers
  std::int16_t motor_current_ma = 0;   ///< |x| ≤ kMaxMotorCurrentMa, else the frame is rejected
  std::uint16_t host_delay_us = 0;     ///< host: that frame's arrival → this frame's write, µs
  std::uint8_t version = kProtocolVersion;  ///< the same layout in versions 1 and 2
};

/// Host → board when it has no torque to give (before the run, no controller).
struct HeartbeatFrame {
  std::uint16_t sequence = 0;
  std::uint8_t flags = 0;  ///< heartbeat:: bits
  std::uint8_t version = kProtocolVersion;  ///< the same layout in versions 1 and 2
};

using Message = std::variant<SensorFrame, CommandFrame, HeartbeatFrame>;

/// The servo's current limit (the paper's 2.5 A, i.e. 1.5 N·m at 0.6 N·m/A).
inline constexpr std::int16_t kMaxMotorCurrentMa = 2500;

/// Decoded frame sizes: header (version, type, sequence) + payload + CRC.
inline constexpr std::size_t kHeaderSize = 4;
inline constexpr std::size_t kCrcSize = 2;
inline constexpr std::size_t kSensorPayloadV1 = 32;
inline constexpr std::size_t kSensorPayload = 34;  ///< version 2
inline constexpr std::size_t kCommandPayload = 6;
inline constexpr std::size_t kHeartbeatPayload = 2;
inline constexpr std::size_t kMaxDecoded = kHeaderSize + kSensorPayload + kCrcSize;  // 40
/// COBS adds one byte per 254 (and one), plus the 0x00 delimiter.
inline constexpr std::size_t kMaxEncoded = kMaxDecoded + kMaxDecoded / 254 + 2;  // 42

/// Bytes on the wire for a message of this type in `version` (COBS and delimiter included).
std::size_t WireSize(FrameType type, std::uint8_t version = kProtocolVersion);

/// The frame of `m` in its version, COBS-encoded, with the trailing 0x00. Returns the number
/// of bytes. A version this codec does not speak is encoded as the newest.
std::size_t Encode(const Message& m, std::span<std::uint8_t, kMaxEncoded> out);

/// Why a frame was refused.
enum class DecodeError : std::uint8_t {
  kNone = 0,
  kCobs,     ///< not valid COBS (a zero inside, or a code past the end)
  kLength,   ///< too short, too long, or not the length its type has
  kCrc,      ///< CRC mismatch
  kVersion,  ///< a protocol version this codec does not speak
  kType,     ///< unknown frame type
  kRange,    ///< a field out of its range (a command beyond the current limit, unknown bits)
};
std::string_view ToString(DecodeError e);

struct Decoded {
  DecodeError error = DecodeError::kNone;
  Message message;
};

/// Decodes one frame: the bytes between two delimiters, without the delimiter, in any version
/// from kOldestProtocolVersion to kProtocolVersion (the message records which). Pure.
Decoded DecodeFrame(std::span<const std::uint8_t> encoded);

/// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor).
std::uint16_t Crc16(std::span<const std::uint8_t> bytes);

/// COBS (Cheshire & Baker 1999). Encode: `out` needs in.size() + in.size()/254 + 1 bytes;
/// returns the size (no delimiter). Decode: returns the size, or -1 if `in` is not COBS or
/// the result does not fit `out`.
std::size_t CobsEncode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);
long CobsDecode(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

/// Splits a byte stream into frames at the delimiter. A run of more than kMaxEncoded bytes
/// without one is noise (or the wrong baud rate): it is dropped and counted, and the reader
/// resynchronises at the next delimiter. Real-time safe (a fixed buffer).
class FrameSplitter {
 public:
  /// Calls on_frame(std::span<const std::uint8_t>) for each complete frame in `bytes`.
  template <typename F>
  void Feed(std::span<const std::uint8_t> bytes, F&& on_frame) {
    for (const std::uint8_t b : bytes) {
      if (b == 0) {
        if (overflow_) {
          overflow_ = false;
        } else if (n_ > 0) {
          on_frame(std::span<const std::uint8_t>(buf_.data(), n_));
        }
        n_ = 0;
        continue;
      }
      if (overflow_) continue;
      if (n_ == buf_.size()) {
        overflow_ = true;
        ++oversized_;
        n_ = 0;
        continue;
      }
      buf_[n_++] = b;
    }
  }
  /// Drops a partial frame (after a reconnect).
  void Reset() { n_ = 0; overflow_ = false; }
  std::uint64_t oversized() const { return oversized_; }

 private:
  std::array<std::uint8_t, kMaxEncoded> buf_{};
  std::size_t n_ = 0;
  bool overflow_ = false;
  std::uint64_t oversized_ = 0;
};

}  // namespace riderless::board
