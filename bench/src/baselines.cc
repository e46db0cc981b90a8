#include "riderless/bench/baselines.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "riderless/input/bounded_text.h"
#include "riderless/input/json_limits.h"
#include "riderless/process/child_process.h"

namespace riderless::bench {
namespace {

using process::ChildProcess;
using namespace std::chrono_literals;

// Limits of what the baselines print (bench/README.md): a cyclictest result of 100 000 bins
// is about 2 MB; ddsperf prints one line per second of a run.
constexpr std::size_t kMaxCyclictestBytes = 16 << 20;
constexpr std::size_t kMaxDdsperfLines = 1 << 20;

double ToUs(double value, const std::string& unit) {
  if (unit == "ns") return value / 1e3;
  if (unit == "ms") return value * 1e3;
  if (unit == "s") return value * 1e6;
  return value;  // "us"
}

std::string Tail(const std::string& s, std::size_t n = 300) {
  std::string t = s.size() > n ? s.substr(s.size() - n) : s;
  std::replace(t.begin(), t.end(), '\n', ' ');
  return t;
}

// cyclictest's result file: what is over the limit or unreadable gives no figures.
std::string ReadResultFile(const std::string& path) {
  try {
    return input::ReadBoundedFile(path, kMaxCyclictestBytes, "cyclictest --json result");
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace

std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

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

std::string LoopbackCycloneConfig() {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
)";
}

namespace {
// The loopback-only Cyclone configuration in a file of its own for one baseline run; "" if it
// cannot be written. The caller removes it.
std::string WriteLoopbackConfig(const std::string& dir, const std::string& what) {
  const std::string path = dir + "/riderless-bench-" + what + "-" + std::to_string(::getpid()) + ".xml";
  std::ofstream out(path);
  out << LoopbackCycloneConfig();
  return out ? path : "";
}
}  // namespace

BaselineResult RunDdsperf(const BaselineOptions& o) {
  BaselineResult r;
  r.note = "real round trip: 2 x what ddsperf prints (it prints half the round trip); "
           "percentiles of the count-weighted mixture of its per-second reports (each "
           "piecewise linear through its min, 50%, 90%, 99%, max); best-effort, waitset, on "
           "loopback only";
  const std::string exe = FindOnPath("ddsperf");
  if (exe.empty()) {
    r.error = "ddsperf not found on PATH (Debian package cyclonedds-tools)";
    return r;
  }
  const std::string config = WriteLoopbackConfig(o.work_dir, "ddsperf");
  if (config.empty()) {
    r.error = "cannot write the Cyclone configuration in " + o.work_dir;
    return r;
  }
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", "file://" + config}};
  const double rate_hz = 1e9 / static_cast<double>(o.period_ns);
  char rate[64];
  std::snprintf(rate, sizeof rate, "%.3fHz", rate_hz);
  const std::string domain = std::to_string(o.domain_id);
  const auto secs = std::to_string(static_cast<int>(std::ceil(o.seconds)));
  const auto pong_secs = std::to_string(static_cast<int>(std::ceil(o.seconds)) + 10);
  r.command = "CYCLONEDDS_URI=file://" + config + " " + exe + " -i " + domain + " -u -D " + secs +
              " ping " + rate + " waitset  (and: ddsperf -i " + domain + " -u pong waitset)";
  try {
    ChildProcess pong({exe, "-i", domain, "-u", "-D", pong_secs, "pong", "waitset"}, env);
    std::this_thread::sleep_for(200ms);
    // -Qminmatch/-Qinitwait: wait for the pong before pinging, and give up if it never shows.
    ChildProcess ping({exe, "-i", domain, "-u", "-D", secs, "-Qminmatch:1", "-Qinitwait:10", "ping", rate,
                       "waitset"},
                      env);
    const int rc = ping.Wait(std::chrono::milliseconds(static_cast<int>(o.seconds * 1000) + 20000));
    pong.Stop(SIGINT, 3s);
    const std::string out = ping.Stdout() + "\n" + ping.Stderr();
    r.figures = ParseDdsperfOutput(out);
    if (!r.figures) {
      r.error = "ddsperf ping printed no round-trip figures (exit " + std::to_string(rc) + "): " + Tail(out);
    }
  } catch (const std::exception& e) {
    r.error = std::string("could not run ddsperf: ") + e.what();
  }
  ::unlink(config.c_str());
  return r;
}

BaselineResult RunCyclictest(const BaselineOptions& o) {
  BaselineResult r;
  r.note = "wake-up latency of an absolute-time clock_nanosleep loop on CLOCK_MONOTONIC at the "
           "same period (what the bench calls jitter); " +
           std::string(o.rt_priority > 0 ? "SCHED_FIFO priority " + std::to_string(o.rt_priority)
                                         : "SCHED_OTHER, like the ping loop");
  const std::string exe = FindOnPath("cyclictest");
  if (exe.empty()) {
    r.error = "cyclictest not found on PATH (Debian package rt-tests)";
    return r;
  }
  const std::string json = o.work_dir + "/riderless-bench-cyclictest-" + std::to_string(::getpid()) + ".json";
  const std::int64_t period_us = std::max<std::int64_t>(1, o.period_ns / 1000);
  const auto loops = std::max<std::int64_t>(10, static_cast<std::int64_t>(o.seconds * 1e6 / static_cast<double>(period_us)));
  // 1 µs bins up to two periods (at least 1 ms); beyond that the reported max bounds p99.
  const auto range = std::clamp<std::int64_t>(2 * period_us, 1000, 100000);
  std::vector<std::string> argv = {exe, "-q", "-l", std::to_string(loops), "-i",
                                   std::to_string(period_us), "-h", std::to_string(range),
                                   "--json=" + json};
  if (o.rt_priority > 0) {
    argv.insert(argv.end(), {"-p", std::to_string(o.rt_priority), "--policy=fifo"});
  } else {
    argv.push_back("--policy=other");
  }
  auto attempt = [&](bool mlock, std::string& why) -> std::optional<BaselineFigures> {
    std::vector<std::string> a = argv;
    if (mlock) a.push_back("-m");
    r.command.clear();
    for (const auto& s : a) r.command += (r.command.empty() ? "" : " ") + s;
    ::unlink(json.c_str());
    try {
      ChildProcess p(a);
      const int rc = p.Wait(std::chrono::milliseconds(static_cast<int>(o.seconds * 1000) + 20000));
      if (rc != 0) {
        if (rc == -1) p.Kill();
        why = "cyclictest exited " + std::to_string(rc) + ": " + Tail(p.Stderr());
        return std::nullopt;
      }
      auto f = ParseCyclictestJson(ReadResultFile(json));
      if (!f) why = "cyclictest wrote no readable --json result";
      return f;
    } catch (const std::exception& e) {
      why = std::string("could not run cyclictest: ") + e.what();
      return std::nullopt;
    }
  };
  std::string why;
  r.figures = attempt(o.mlock, why);
  if (!r.figures && o.mlock) {
    std::string why2;
    r.figures = attempt(false, why2);  // mlockall may need privileges: try without
    if (!r.figures) why += "; without -m: " + why2;
  }
  if (!r.figures) r.error = why;
  ::unlink(json.c_str());
  return r;
}

BaselineResult RunRawPingPong(const BaselineOptions& o, const std::string& bin_dir,
                              const std::string& ping_vendor, const std::string& pong_vendor) {
  BaselineResult r;
  r.note = "the bench's round trip on the vendors' own APIs (bench/raw/): same types, topics, "
           "QoS and period, loopback only; nearest-rank percentiles of the answered cycles";
  const std::string ping_exe = bin_dir + "/riderless-raw-" + ping_vendor;
  const std::string pong_exe = bin_dir + "/riderless-raw-" + pong_vendor;
  for (const auto& exe : {ping_exe, pong_exe}) {
    if (::access(exe.c_str(), X_OK) != 0) {
      r.error = exe + " not found (built with riderless-bench, in the same folder)";
      return r;
    }
  }
  const std::string config = WriteLoopbackConfig(o.work_dir, "raw");
  if (config.empty()) {
    r.error = "cannot write the Cyclone configuration in " + o.work_dir;
    return r;
  }
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", "file://" + config}};
  const std::string domain = std::to_string(o.domain_id);
  const std::int64_t period_us = std::max<std::int64_t>(50, o.period_ns / 1000);
  const auto cycles = std::max<std::int64_t>(
      10, static_cast<std::int64_t>(o.seconds * 1e6 / static_cast<double>(period_us)));
  const std::vector<std::string> ping_argv = {ping_exe, "ping", "--domain", domain, "--period-us",
                                              std::to_string(period_us), "--cycles",
                                              std::to_string(cycles), "--warmup", "100"};
  for (const auto& a : ping_argv) r.command += (r.command.empty() ? "" : " ") + a;
  r.command += "  (and: " + pong_exe + " pong --domain " + domain + ")";
  try {
    ChildProcess pong({pong_exe, "pong", "--domain", domain, "--duration",
                       std::to_string(static_cast<int>(std::ceil(o.seconds)) + 40)},
                      env);
    ChildProcess ping(ping_argv, env);
    const int rc = ping.Wait(std::chrono::milliseconds(static_cast<int>(o.seconds * 1000) + 30000));
    pong.Stop(SIGTERM, 3s);
    if (rc != 0) {
      if (rc == -1) ping.Kill();
      r.error = "raw ping exited " + std::to_string(rc) + ": " + Tail(ping.Stderr());
    } else {
      std::vector<double> rtt_us;
      std::uint64_t lost = 0;
      for (const std::string& line : ping.StdoutLines()) {
        const long long ns = std::stoll(line);
        if (ns < 0) {
          ++lost;
        } else {
          rtt_us.push_back(static_cast<double>(ns) / 1e3);
        }
      }
      if (rtt_us.empty()) {
        r.error = "the raw ping got no answer in its run";
      } else {
        std::sort(rtt_us.begin(), rtt_us.end());
        auto q = [&](double f) {
          const auto rank = static_cast<std::size_t>(std::ceil(f * static_cast<double>(rtt_us.size())));
          return rtt_us[std::min(rtt_us.size() - 1, rank > 0 ? rank - 1 : 0)];
        };
        r.figures = BaselineFigures{q(0.5), q(0.9), q(0.99), rtt_us.back(), rtt_us.size()};
        r.note += "; " + std::to_string(lost) + " of " + std::to_string(lost + rtt_us.size()) +
                  " cycles unanswered within their period";
      }
    }
  } catch (const std::exception& e) {
    r.error = std::string("could not run the raw ping-pong: ") + e.what();
  }
  ::unlink(config.c_str());
  return r;
}

nlohmann::ordered_json ToJson(const std::optional<BaselineFigures>& f) {
  if (!f) return nullptr;
  auto r3 = [](double v) { return std::round(v * 1000) / 1000; };
  return {{"p50", r3(f->p50)}, {"p90", r3(f->p90)}, {"p99", r3(f->p99)}, {"max", r3(f->max)},
          {"samples", f->samples}};
}

}  // namespace riderless::bench
