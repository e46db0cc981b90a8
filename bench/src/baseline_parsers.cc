#include "riderless/bench/baselines.h"

// The parsers of what the baseline tools print, apart from the runners (baselines.cc) so that
// the fuzz targets compile them without the bus.

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"

namespace riderless::bench {
namespace {

// ddsperf prints one line per second of a run (bench/README.md, "Limits").
constexpr std::size_t kMaxDdsperfLines = 1 << 20;

double ToUs(double value, const std::string& unit) {
  if (unit == "ns") return value / 1e3;
  if (unit == "ms") return value * 1e3;
  if (unit == "s") return value * 1e6;
  return value;  // "us"
}

}  // namespace

std::optional<BaselineFigures> ParseDdsperfOutput(const std::string& text) {
  // [pid] 1.000  host:pid size 12 mean 24.979us min 12.208us 50% 18.104us 90% 34.540us
  //   99% 51.824us max 494.905us cnt 997
  static const std::regex line(
      R"(min ([0-9.]+)(ns|us|ms|s) 50% ([0-9.]+)(ns|us|ms|s) 90% ([0-9.]+)(ns|us|ms|s) 99% ([0-9.]+)(ns|us|ms|s) max ([0-9.]+)(ns|us|ms|s) cnt ([0-9]+))");
  // Each report is one second: at a control rate that is ~100 samples, so its "99%" is its
  // largest sample or so, and averaging the seconds' percentiles would overstate the run's
  // p99. Instead each second is taken as a distribution, piecewise linear through its
  // (min, 0) (p50, .5) (p90, .9) (p99, .99) (max, 1), and the run's quantiles are those of
  // their count-weighted mixture.
  struct Second {
    std::array<double, 5> x;
    double n;
  };
  static constexpr std::array<double, 5> kF = {0, 0.5, 0.9, 0.99, 1.0};
  std::vector<Second> seconds;
  double lo = 1e300, hi = 0, n = 0;
  // Line by line, and only lines of a plausible length: libstdc++'s std::regex recurses once
  // per character matched, so a long run of digits overflowed the stack (issue 10's fuzzer).
  // A report line is under 200 characters; anything longer is not one of ddsperf's.
  std::size_t begin = 0;
  for (std::size_t lines = 0; begin < text.size() && lines < kMaxDdsperfLines; ++lines) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::size_t length = end - begin;
    const std::size_t first = begin;
    begin = end + 1;
    if (length > 512) continue;
    const std::string one = text.substr(first, length);
    std::smatch m;
    if (!std::regex_search(one, m, line)) continue;
    Second sec{};
    try {
      const auto cnt = std::stoull(m[11]);
      if (cnt == 0) continue;
      for (std::size_t k = 0; k < 5; ++k) {
        sec.x[k] = ToUs(std::stod(m[1 + 2 * k]), m[2 + 2 * k]);
        if (!std::isfinite(sec.x[k]) || sec.x[k] > 1e12) throw std::out_of_range("figure");
      }
      sec.n = static_cast<double>(cnt);
    } catch (const std::logic_error&) {  // "1.2.3.", 10^400: not a figure ddsperf prints
      continue;
    }
    for (std::size_t k = 1; k < 5; ++k) sec.x[k] = std::max(sec.x[k], sec.x[k - 1]);
    lo = std::min(lo, sec.x[0]);
    hi = std::max(hi, sec.x[4]);
    n += sec.n;
    seconds.push_back(sec);
  }
  if (seconds.empty()) return std::nullopt;
  auto cdf = [&](double x) {
    double f = 0;
    for (const auto& sec : seconds) {
      double fi = 1;
      if (x < sec.x[0]) {
        fi = 0;
      } else {
        for (std::size_t k = 1; k < 5; ++k) {
          if (x < sec.x[k]) {
            fi = kF[k - 1] + (kF[k] - kF[k - 1]) * (x - sec.x[k - 1]) / (sec.x[k] - sec.x[k - 1]);
            break;
          }
        }
      }
      f += sec.n * fi;
    }
    return f / n;
  };
  auto quantile = [&](double q) {
    double a = lo, b = hi;
    for (int i = 0; i < 100 && b - a > 1e-6; ++i) {
      const double mid = 0.5 * (a + b);
      (cdf(mid) < q ? a : b) = mid;
    }
    return b;
  };
  // ddsperf prints half the round trip: double everything to the real round trip.
  return BaselineFigures{2 * quantile(0.5), 2 * quantile(0.9), 2 * quantile(0.99), 2 * hi,
                         static_cast<std::uint64_t>(n)};
}

std::optional<BaselineFigures> ParseCyclictestJson(const std::string& text) {
  // cyclictest's --json: {"thread": {"0": {"histogram": {"<us>": count, ...}, "cycles": n,
  // "max": us, ...}}, ...}. A histogram has one key per µs bin (up to 100 000 of them).
  try {
    input::CheckJsonLimits(text,
                           {.max_bytes = kMaxCyclictestBytes,
                            .max_depth = 8,
                            .max_array_length = 1024,
                            .max_object_members = 200000,
                            .max_string_length = 4096},
                           "cyclictest --json", "cyclictest's JSON result");
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("thread")) return std::nullopt;
  const auto& threads = j["thread"];
  if (!threads.is_object() || threads.empty()) return std::nullopt;
  const auto& t = threads.begin().value();
  if (!t.is_object() || !t.contains("histogram") || !t.contains("cycles")) return std::nullopt;
  const auto& histogram = t["histogram"];
  if (!histogram.is_object() || !t["cycles"].is_number_unsigned()) return std::nullopt;
  const auto cycles = t["cycles"].get<std::uint64_t>();
  double mx = 0.0;
  if (t.contains("max")) {
    if (!t["max"].is_number()) return std::nullopt;
    mx = t["max"].get<double>();
    if (!std::isfinite(mx)) return std::nullopt;
  }
  std::vector<std::pair<double, std::uint64_t>> bins;
  std::uint64_t in_range = 0;
  for (const auto& [k, v] : histogram.items()) {
    char* end = nullptr;
    const double us = std::strtod(k.c_str(), &end);
    if (k.empty() || end != k.c_str() + k.size() || !std::isfinite(us)) return std::nullopt;
    if (!v.is_number_unsigned()) return std::nullopt;
    const auto c = v.get<std::uint64_t>();
    if (c > cycles - in_range) return std::nullopt;  // more in the bins than cycles were run
    bins.emplace_back(us, c);
    in_range += c;
  }
  std::sort(bins.begin(), bins.end());
  auto percentile = [&](double q) {
    const auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(cycles)));
    std::uint64_t seen = 0;
    for (const auto& [us, c] : bins) {
      seen += c;
      if (seen >= rank) return us;
    }
    return mx;  // in the overflow above the histogram's range: the max bounds it
  };
  if (cycles == 0) return std::nullopt;
  return BaselineFigures{percentile(0.5), percentile(0.9), percentile(0.99), mx, cycles};
}

}  // namespace riderless::bench
