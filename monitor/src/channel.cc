#include "riderless/monitor/channel.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace riderless::monitor {

std::string_view LevelName(Level level) {
  switch (level) {
    case Level::kOk: return "OK";
    case Level::kWarn: return "WARN";
    case Level::kError: return "ERROR";
    case Level::kStale: return "STALE";
  }
  return "?";
}

Level ParseLevel(std::string_view name) {
  for (Level l : {Level::kOk, Level::kWarn, Level::kError, Level::kStale}) {
    if (LevelName(l) == name) return l;
  }
  throw std::invalid_argument("level \"" + std::string(name) +
                              "\" is not one of OK, WARN, ERROR, STALE");
}

SlidingWindow::SlidingWindow(std::int64_t window_ns, std::int64_t bin_ns)
    : bins_(static_cast<std::size_t>(std::max<std::int64_t>(1, window_ns / std::max<std::int64_t>(1, bin_ns)))),
      bin_ns_(std::max<std::int64_t>(1, bin_ns)) {}

void SlidingWindow::Advance(std::int64_t now_ns) {
  const std::int64_t bin = now_ns / bin_ns_;
  if (head_ == INT64_MIN) {
    head_ = bin;
    return;
  }
  if (bin <= head_) return;  // same bin, or time went backwards (ignored)
  const auto n = static_cast<std::int64_t>(bins_.size());
  if (bin - head_ >= n) {
    Clear();
    head_ = bin;
    return;
  }
  for (std::int64_t b = head_ + 1; b <= bin; ++b) {
    Bin& x = bins_[static_cast<std::size_t>(b % n)];
    hits_ -= x.hits;
    total_ -= x.total;
    x = Bin{};
  }
  head_ = bin;
}

void SlidingWindow::Add(std::int64_t now_ns, std::uint32_t hits, std::uint32_t total) {
  Advance(now_ns);
  const auto n = static_cast<std::int64_t>(bins_.size());
  Bin& x = bins_[static_cast<std::size_t>(head_ % n)];
  x.hits += hits;
  x.total += total;
  hits_ += hits;
  total_ += total;
}

void SlidingWindow::Clear() {
  std::fill(bins_.begin(), bins_.end(), Bin{});
  hits_ = 0;
  total_ = 0;
}

}  // namespace riderless::monitor
