#pragma once

/// @file
/// The level of one rule for one subject, with hysteresis: the building block every rule
/// uses so that a level never flaps. Also the fixed-size sliding window the windowed rules
/// (fraction saturated, misses per second) count in. Both are allocation-free after
/// construction and O(1) per sample, so the engine keeps up with many bicycles.

#include <cstdint>
#include <string_view>
#include <vector>

#include "riderless/bus/messages.h"

namespace riderless::monitor {

/// OK < WARN < ERROR < STALE, numerically as in ROS 2 diagnostic_msgs/DiagnosticStatus
/// (STALE is the worst: nothing is known).
using Level = bus::HealthLevel;

/// "OK" | "WARN" | "ERROR" | "STALE".
std::string_view LevelName(Level level);
/// Inverse of LevelName; throws std::invalid_argument naming the accepted values.
Level ParseLevel(std::string_view name);

inline Level Max(Level a, Level b) { return a < b ? b : a; }

/// One level with hysteresis in time: a higher level is taken at once; a lower one only
/// after every proposal for `hold_ns` stayed below the current level, and then the level
/// drops to the highest level proposed during that hold (so ERROR may step down to WARN
/// before OK). Thresholds with a value band (roll) add hysteresis in value on top.
class Channel {
 public:
  Level level() const { return level_; }

  /// Proposes `desired` at monitor time `now_ns`. Returns true when the level changed (the
  /// caller then emits an event); `previous()` is what it was before.
  bool Propose(Level desired, std::int64_t now_ns, std::int64_t hold_ns) {
    if (desired >= level_) {
      below_since_ns_ = kNever;
      if (desired == level_) return false;
      previous_ = level_;
      level_ = desired;
      return true;
    }
    if (below_since_ns_ == kNever) {
      below_since_ns_ = now_ns;
      below_max_ = desired;
    } else {
      below_max_ = Max(below_max_, desired);
    }
    if (now_ns - below_since_ns_ < hold_ns) return false;
    previous_ = level_;
    level_ = below_max_;
    below_since_ns_ = kNever;
    return true;
  }

  /// Sets the level now, without hysteresis (for explicit state machines such as an accepted
  /// schedule clearing a rejection). Returns true when it changed.
  bool Force(Level level) {
    below_since_ns_ = kNever;
    if (level == level_) return false;
    previous_ = level_;
    level_ = level;
    return true;
  }

  Level previous() const { return previous_; }

 private:
  static constexpr std::int64_t kNever = INT64_MIN;
  Level level_ = Level::kOk;
  Level previous_ = Level::kOk;
  Level below_max_ = Level::kOk;
  std::int64_t below_since_ns_ = kNever;
};

/// Counts (hits, total) over the last `window_ns` of monitor time, in bins of `bin_ns`.
/// Memory is allocated once, at construction.
class SlidingWindow {
 public:
  SlidingWindow(std::int64_t window_ns, std::int64_t bin_ns);

  /// Adds to the bin of `now_ns` (after expiring bins older than the window).
  void Add(std::int64_t now_ns, std::uint32_t hits, std::uint32_t total);
  /// Expires bins older than the window.
  void Advance(std::int64_t now_ns);
  void Clear();

  std::uint64_t hits() const { return hits_; }
  std::uint64_t total() const { return total_; }
  double fraction() const {
    return total_ == 0 ? 0.0 : static_cast<double>(hits_) / static_cast<double>(total_);
  }
  std::int64_t window_ns() const { return bin_ns_ * static_cast<std::int64_t>(bins_.size()); }

 private:
  struct Bin {
    std::uint32_t hits = 0;
    std::uint32_t total = 0;
  };
  std::vector<Bin> bins_;
  std::int64_t bin_ns_;
  std::int64_t head_ = INT64_MIN;  // absolute bin number of the newest bin
  std::uint64_t hits_ = 0;
  std::uint64_t total_ = 0;
};

}  // namespace riderless::monitor
