// The serial line from a bicycle's board (board/PROTOCOL.md), as riderless-plant --hardware
// reads it: any bytes split into frames, each frame decoded, every accepted sensor frame fed
// to the estimator. The bytes are hostile (a wrong baud rate, a noisy cable, a foreign
// device): nothing may crash, read out of bounds or loop, and what the codec accepts must
// be what it would itself have sent.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <variant>

#include "riderless/board/protocol.h"
#include "riderless/plant/board_estimator.h"

namespace {

using namespace riderless;

void Check(bool ok) {
  if (!ok) std::abort();  // an invariant the fuzzer found broken
}

void OnFrame(std::span<const std::uint8_t> frame, plant::BoardEstimator& estimator) {
  Check(frame.size() <= board::kMaxEncoded);
  const board::Decoded d = board::DecodeFrame(frame);
  if (d.error != board::DecodeError::kNone) return;
  // Accepted: encoding the message again gives the same bytes (the frame is canonical).
  std::array<std::uint8_t, board::kMaxEncoded> again{};
  const std::size_t n = board::Encode(d.message, again);
  Check(n == frame.size() + 1 && again[n - 1] == 0);
  for (std::size_t i = 0; i < frame.size(); ++i) Check(again[i] == frame[i]);
  if (const auto* sensor = std::get_if<board::SensorFrame>(&d.message)) {
    const plant::PlantState s = estimator.Update(*sensor);
    // Whatever the readings, the speed is a number and never negative.
    Check(std::isfinite(s.v) && s.v >= 0.0);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  board::FrameSplitter splitter;
  plant::BoardEstimator estimator;
  // Two reads, as a serial port delivers bytes in arbitrary pieces.
  const std::span<const std::uint8_t> bytes(data, size);
  const std::size_t cut = size / 3;
  splitter.Feed(bytes.first(cut), [&](auto frame) { OnFrame(frame, estimator); });
  splitter.Feed(bytes.subspan(cut), [&](auto frame) { OnFrame(frame, estimator); });
  return 0;
}
