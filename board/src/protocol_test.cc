#include "riderless/board/protocol.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace riderless::board {
namespace {

std::vector<std::uint8_t> Bytes(std::initializer_list<int> l) {
  std::vector<std::uint8_t> v;
  for (int x : l) v.push_back(static_cast<std::uint8_t>(x));
  return v;
}

std::vector<std::uint8_t> Cobs(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out(in.size() + in.size() / 254 + 1);
  out.resize(CobsEncode(in, out));
  return out;
}

SensorFrame SampleSensor() {
  SensorFrame s;
  s.sequence = 0xFFFE;
  s.board_time_us = 0xFFFFFF00u;
  s.gyro = -12345;
  s.steer_adc = 1234;
  s.pendulum_adc = 2048;
  s.wheel_pulses = 0x01020304;
  s.pulse_period_us = 61000;
  s.since_pulse_us = 0;  // zeros inside exercise COBS
  s.motor_current_ma = -2500;
  s.status = status::kWatchdog | status::kEmulated;
  s.last_command_sequence = 77;
  s.command_delay_us = 1300;
  s.rx_errors = 3;
  s.accel_lat = -1234;  // -1.234 m/s²
  return s;
}

std::vector<std::uint8_t> Wire(const Message& m) {
  std::array<std::uint8_t, kMaxEncoded> buf{};
  const std::size_t n = Encode(m, buf);
  return {buf.begin(), buf.begin() + static_cast<long>(n)};
}

TEST(Crc16Test, CheckValueOfTheCcittFalseVariant) {
  const std::string s = "123456789";
  EXPECT_EQ(Crc16({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0x29B1);
}

TEST(CobsTest, KnownVectors) {
  EXPECT_EQ(Cobs(Bytes({0x00})), Bytes({0x01, 0x01}));
  EXPECT_EQ(Cobs(Bytes({0x00, 0x00})), Bytes({0x01, 0x01, 0x01}));
  EXPECT_EQ(Cobs(Bytes({0x11, 0x22, 0x00, 0x33})), Bytes({0x03, 0x11, 0x22, 0x02, 0x33}));
  EXPECT_EQ(Cobs(Bytes({0x11, 0x22, 0x33, 0x44})), Bytes({0x05, 0x11, 0x22, 0x33, 0x44}));
  EXPECT_EQ(Cobs(Bytes({0x11, 0x00, 0x00, 0x00})), Bytes({0x02, 0x11, 0x01, 0x01, 0x01}));
  std::vector<std::uint8_t> run(254);
  for (int i = 0; i < 254; ++i) run[i] = static_cast<std::uint8_t>(i + 1);
  const auto enc = Cobs(run);
  ASSERT_EQ(enc.size(), 256u);
  EXPECT_EQ(enc.front(), 0xFF);
  EXPECT_EQ(enc.back(), 0x01);
}

TEST(CobsTest, RoundTripsAndRefusesZerosAndOverruns) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint8_t> in(rng() % 600);
    for (auto& b : in) b = static_cast<std::uint8_t>(rng() % 4 == 0 ? 0 : rng());
    const auto enc = Cobs(in);
    for (auto b : enc) ASSERT_NE(b, 0);
    std::vector<std::uint8_t> out(in.size() + 1);
    const long n = CobsDecode(enc, out);
    ASSERT_EQ(n, static_cast<long>(in.size()));
    out.resize(in.size());
    EXPECT_EQ(out, in);
  }
  std::array<std::uint8_t, 8> out{};
  EXPECT_EQ(CobsDecode(Bytes({0x03, 0x11, 0x00}), out), -1);      // a zero inside
  EXPECT_EQ(CobsDecode(Bytes({0x05, 0x11, 0x22}), out), -1);      // a code past the end
  EXPECT_EQ(CobsDecode(Bytes({0x09, 1, 2, 3, 4, 5, 6, 7, 8}), std::span(out).first(4)), -1);
}

TEST(ProtocolTest, EveryFrameTypeRoundTrips) {
  const SensorFrame s = SampleSensor();
  auto w = Wire(s);
  EXPECT_EQ(w.size(), WireSize(FrameType::kSensor));
  EXPECT_EQ(w.back(), 0);
  Decoded d = DecodeFrame(std::span(w).first(w.size() - 1));
  ASSERT_EQ(d.error, DecodeError::kNone);
  const auto& r = std::get<SensorFrame>(d.message);
  EXPECT_EQ(r.sequence, s.sequence);
  EXPECT_EQ(r.board_time_us, s.board_time_us);
  EXPECT_EQ(r.gyro, s.gyro);
  EXPECT_EQ(r.steer_adc, s.steer_adc);
  EXPECT_EQ(r.pendulum_adc, s.pendulum_adc);
  EXPECT_EQ(r.wheel_pulses, s.wheel_pulses);
  EXPECT_EQ(r.pulse_period_us, s.pulse_period_us);
  EXPECT_EQ(r.since_pulse_us, s.since_pulse_us);
  EXPECT_EQ(r.motor_current_ma, s.motor_current_ma);
  EXPECT_EQ(r.status, s.status);
  EXPECT_EQ(r.last_command_sequence, s.last_command_sequence);
  EXPECT_EQ(r.command_delay_us, s.command_delay_us);
  EXPECT_EQ(r.rx_errors, s.rx_errors);
  EXPECT_EQ(r.accel_lat, s.accel_lat);
  EXPECT_EQ(r.version, 2);

  const CommandFrame c{9, 0xFFFE, 1234, 456};
  w = Wire(c);
  EXPECT_EQ(w.size(), WireSize(FrameType::kCommand));
  d = DecodeFrame(std::span(w).first(w.size() - 1));
  ASSERT_EQ(d.error, DecodeError::kNone);
  const auto& rc = std::get<CommandFrame>(d.message);
  EXPECT_EQ(rc.sequence, 9);
  EXPECT_EQ(rc.answers_sequence, 0xFFFE);
  EXPECT_EQ(rc.motor_current_ma, 1234);
  EXPECT_EQ(rc.host_delay_us, 456);

  w = Wire(HeartbeatFrame{10, heartbeat::kReady});
  EXPECT_EQ(w.size(), WireSize(FrameType::kHeartbeat));
  d = DecodeFrame(std::span(w).first(w.size() - 1));
  ASSERT_EQ(d.error, DecodeError::kNone);
  EXPECT_EQ(std::get<HeartbeatFrame>(d.message).flags, heartbeat::kReady);
}

// PROTOCOL.md's worked examples, byte for byte (version 1, and the same frame in version 2).
TEST(ProtocolTest, TheSpecificationsExample) {
  EXPECT_EQ(Wire(HeartbeatFrame{1, heartbeat::kReady, 1}),
            Bytes({0x04, 0x01, 0x03, 0x01, 0x02, 0x01, 0x03, 0xE7, 0xE0, 0x00}));
  const auto v2 = Wire(HeartbeatFrame{1, heartbeat::kReady, 2});
  const std::uint16_t crc = Crc16(Bytes({0x02, 0x03, 0x01, 0x00, 0x01, 0x00}));
  EXPECT_EQ(v2, Bytes({0x04, 0x02, 0x03, 0x01, 0x02, 0x01, 0x03, crc & 0xFF, crc >> 8, 0x00}));
}

// The sizes docs/board-link.md's serial budget is computed from.
TEST(ProtocolTest, WireSizes) {
  EXPECT_EQ(WireSize(FrameType::kSensor, 1), 40u);
  EXPECT_EQ(WireSize(FrameType::kSensor, 2), 42u);
  EXPECT_EQ(WireSize(FrameType::kSensor), 42u);
  EXPECT_EQ(WireSize(FrameType::kCommand), 14u);
  EXPECT_EQ(WireSize(FrameType::kHeartbeat), 10u);
  EXPECT_EQ(WireSize(FrameType::kCommand, 1), 14u);
  EXPECT_EQ(WireSize(FrameType::kHeartbeat, 1), 10u);
}

// A version-1 board's frames still decode, say so, and carry no accelerometer; encoded
// again they are the same bytes (what the gateway answers such a board in).
TEST(ProtocolTest, VersionOneFramesDecodeAsVersionOne) {
  SensorFrame s = SampleSensor();
  s.version = 1;
  const auto w = Wire(s);
  EXPECT_EQ(w.size(), 40u);
  EXPECT_EQ(w[1], 1);  // the version byte (COBS leaves a non-zero first byte in place)
  const Decoded d = DecodeFrame(std::span(w).first(w.size() - 1));
  ASSERT_EQ(d.error, DecodeError::kNone);
  const auto& r = std::get<SensorFrame>(d.message);
  EXPECT_EQ(r.version, 1);
  EXPECT_EQ(r.accel_lat, 0);
  EXPECT_EQ(r.rx_errors, s.rx_errors);
  EXPECT_EQ(Wire(r), w);
  // ACCEL_FAULT is a version-2 bit: unknown to version 1, so refused there.
  s.status |= status::kAccelFault;
  const auto w1 = Wire(s);
  EXPECT_EQ(DecodeFrame(std::span(w1).first(w1.size() - 1)).error, DecodeError::kRange);
  s.version = 2;
  const auto w2 = Wire(s);
  EXPECT_EQ(DecodeFrame(std::span(w2).first(w2.size() - 1)).error, DecodeError::kNone);
}

TEST(ProtocolTest, EverySingleBitFlipIsRefused) {
  const auto w = Wire(SampleSensor());
  for (std::size_t i = 0; i + 1 < w.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      auto bad = w;
      bad[i] ^= static_cast<std::uint8_t>(1u << bit);
      if (bad[i] == 0) continue;  // a new delimiter: the splitter cuts the frame (tested below)
      const Decoded d = DecodeFrame(std::span(bad).first(bad.size() - 1));
      EXPECT_NE(d.error, DecodeError::kNone) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(ProtocolTest, RefusalsSayWhy) {
  auto w = Wire(CommandFrame{1, 2, 3, 4});
  EXPECT_EQ(DecodeFrame(std::span(w).first(3)).error, DecodeError::kCobs);  // torn mid-block
  // Out-of-range current, version 3, unknown type: each with a correct CRC.
  auto raw_frame = [](std::vector<std::uint8_t> raw) {
    const std::uint16_t crc = Crc16(raw);
    raw.push_back(static_cast<std::uint8_t>(crc));
    raw.push_back(static_cast<std::uint8_t>(crc >> 8));
    return Cobs(raw);
  };
  // 2501 mA = 0x09C5
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({1, 2, 0, 0, 0, 0, 0xC5, 0x09, 0, 0}))).error,
            DecodeError::kRange);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({1, 2, 0, 0, 0, 0, 0xC4, 0x09, 0, 0}))).error,
            DecodeError::kNone);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({3, 2, 0, 0, 0, 0, 0, 0, 0, 0}))).error,
            DecodeError::kVersion);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({0, 2, 0, 0, 0, 0, 0, 0, 0, 0}))).error,
            DecodeError::kVersion);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({2, 2, 0, 0, 0, 0, 0, 0, 0, 0}))).error,
            DecodeError::kNone);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({1, 9, 0, 0, 0, 0, 0, 0, 0, 0}))).error,
            DecodeError::kType);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({1, 2, 0, 0, 0, 0, 0, 0}))).error, DecodeError::kLength);
  EXPECT_EQ(DecodeFrame(raw_frame(Bytes({1, 3, 0, 0, 0x80, 0}))).error, DecodeError::kRange);
  std::vector<std::uint8_t> long_frame(kMaxEncoded + 1, 0x01);
  EXPECT_EQ(DecodeFrame(long_frame).error, DecodeError::kLength);
}

TEST(FrameSplitterTest, ResynchronisesAfterNoiseAndCountsRunsWithoutDelimiter) {
  FrameSplitter split;
  std::vector<std::vector<std::uint8_t>> frames;
  auto collect = [&](std::span<const std::uint8_t> f) { frames.emplace_back(f.begin(), f.end()); };
  std::vector<std::uint8_t> stream(200, 0x55);  // noise longer than any frame, no delimiter
  const auto good = Wire(SampleSensor());
  stream.push_back(0);
  stream.insert(stream.end(), good.begin(), good.end());
  stream.insert(stream.end(), {0x13, 0x37, 0x00});  // a short garbage frame
  stream.insert(stream.end(), good.begin(), good.end());
  // Fed in odd-sized pieces, as a serial port delivers.
  for (std::size_t i = 0; i < stream.size(); i += 7) {
    split.Feed(std::span(stream).subspan(i, std::min<std::size_t>(7, stream.size() - i)), collect);
  }
  EXPECT_EQ(split.oversized(), 1u);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(DecodeFrame(frames[0]).error, DecodeError::kNone);
  EXPECT_NE(DecodeFrame(frames[1]).error, DecodeError::kNone);
  EXPECT_EQ(DecodeFrame(frames[2]).error, DecodeError::kNone);
}

// Hostile bytes: whatever comes, the decoder answers (most often "no") and reads nothing
// outside its span. The libFuzzer target does the same without end; this runs in ctest.
TEST(ProtocolTest, RandomBytesNeverCrashTheDecoder) {
  std::mt19937_64 rng(11);
  FrameSplitter split;
  std::uint64_t accepted = 0, frames = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<std::uint8_t> buf(rng() % 90);
    for (auto& b : buf) b = static_cast<std::uint8_t>(rng() % 3 == 0 ? 0 : rng());
    split.Feed(buf, [&](std::span<const std::uint8_t> f) {
      ++frames;
      if (DecodeFrame(f).error == DecodeError::kNone) ++accepted;
    });
    (void)DecodeFrame(buf);
  }
  EXPECT_GT(frames, 10000u);
  EXPECT_LT(accepted, frames / 1000 + 1);  // a 16-bit CRC passes about 1 in 65 536
}

}  // namespace
}  // namespace riderless::board
