#include "riderless/bench/distribution.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace riderless::bench {

nlohmann::ordered_json Histogram::ToJson() const {
  nlohmann::ordered_json j;
  j["edges_us"] = edges_us;
  j["counts"] = counts;
  return j;
}

void Distribution::Append(const Distribution& other) {
  samples_.insert(samples_.end(), other.samples_.begin(), other.samples_.end());
  sorted_ = false;
}

void Distribution::Sort() const {
  if (sorted_) return;
  sorted_samples_ = samples_;
  std::sort(sorted_samples_.begin(), sorted_samples_.end());
  sorted_ = true;
}

double Distribution::Percentile(double q) const {
  if (samples_.empty()) return 0;
  Sort();
  const auto n = sorted_samples_.size();
  // Nearest rank: the smallest sample with at least q·n samples at or below it.
  auto rank = static_cast<std::size_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(n)));
  rank = std::clamp<std::size_t>(rank, 1, n);
  return sorted_samples_[rank - 1];
}

double Distribution::Mean() const {
  if (samples_.empty()) return 0;
  return std::accumulate(samples_.begin(), samples_.end(), 0.0) / static_cast<double>(samples_.size());
}

Histogram Distribution::MakeHistogram(double lo_us, double hi_us, int per_decade) const {
  Histogram h;
  const int bins = static_cast<int>(std::ceil(std::log10(hi_us / lo_us) * per_decade));
  for (int i = 0; i <= bins; ++i) h.edges_us.push_back(lo_us * std::pow(10.0, static_cast<double>(i) / per_decade));
  h.counts.assign(static_cast<std::size_t>(bins), 0);
  for (double x : samples_) {
    int b = x <= lo_us ? 0 : static_cast<int>(std::floor(std::log10(x / lo_us) * per_decade));
    b = std::clamp(b, 0, bins - 1);
    ++h.counts[static_cast<std::size_t>(b)];
  }
  // Trim empty bins at both ends so the report stays short.
  std::size_t first = 0, last = h.counts.size();
  while (first < last && h.counts[first] == 0) ++first;
  while (last > first && h.counts[last - 1] == 0) --last;
  if (first == last) return Histogram{};
  Histogram t;
  t.edges_us.assign(h.edges_us.begin() + static_cast<std::ptrdiff_t>(first),
                    h.edges_us.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  t.counts.assign(h.counts.begin() + static_cast<std::ptrdiff_t>(first),
                  h.counts.begin() + static_cast<std::ptrdiff_t>(last));
  return t;
}

nlohmann::ordered_json Distribution::ToJson() const {
  nlohmann::ordered_json j;
  auto put = [&](const char* k, double v) {
    if (samples_.empty()) {
      j[k] = nullptr;
    } else {
      j[k] = std::round(v * 1000) / 1000;  // ns resolution is all the clock gives
    }
  };
  put("p50", Percentile(0.50));
  put("p90", Percentile(0.90));
  put("p99", Percentile(0.99));
  put("p99_9", Percentile(0.999));
  put("max", Max());
  put("min", Min());
  put("mean", Mean());
  j["count"] = samples_.size();
  return j;
}

}  // namespace riderless::bench
