#pragma once

/// @file
/// The clock both ends of the link keep their times on: CLOCK_MONOTONIC in ns (the bus's
/// *_time_ns fields use the same clock, so a gateway's frame arrival is a State's sample time).

#include <time.h>

#include <cstdint>

namespace riderless::board {

inline std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline timespec ToTimespec(std::int64_t ns) {
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}

}  // namespace riderless::board
