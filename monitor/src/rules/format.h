#pragma once

// Private to the monitor's rules: units for messages, and the message formatter. Messages
// are built only when a level changes, never on the per-sample path.

#include <algorithm>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <string>

namespace riderless::monitor {

inline constexpr double kRadToDeg = 180.0 / std::numbers::pi;
inline constexpr std::int64_t kNever = INT64_MIN / 2;  // far in the past, safe to subtract from

inline double Ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }
inline double Sec(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

[[gnu::format(printf, 1, 2)]] inline std::string Fmt(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  return std::string(buf, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}

}  // namespace riderless::monitor
