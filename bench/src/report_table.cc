// The report as a person reads it first: one row per run, where the latency went, the
// baselines of the same run.

#include "report_table.h"

#include <cstdio>
#include <string>

namespace riderless::bench {
namespace {

using nlohmann::ordered_json;

std::string Label(const ordered_json& run) {
  const std::string kind = run.value("kind", std::string("ping-pong"));
  return (kind == "ping-pong" ? "" : kind.substr(5) + " ") + run["pairing"].get<std::string>();
}

}  // namespace

void PrintReportTable(const ordered_json& r) {
  auto fmt = [](const ordered_json& v, const char* f) {
    char b[32];
    if (v.is_number()) {
      std::snprintf(b, sizeof b, f, v.get<double>());
      return std::string(b);
    }
    return std::string("n/a");
  };
  auto num = [&](const ordered_json& v) { return fmt(v, "%.1f"); };
  auto ratio = [&](const ordered_json& v) { return fmt(v, "%.2f"); };
  std::fprintf(stderr, "\n%-24s %8s %7s %7s %9s %9s %9s %9s | %9s %9s | %8s %8s %8s %8s\n",
               "pairing", "cycles", "misses", "stalled", "lat p50", "p99", "p99.9", "max", "jit p99",
               "max", "p50/raw", "p99/raw", "p99/dds", "jit/ct");
  for (const auto& x : r["runs"]) {
    const std::string stalled = x.contains("misses_in_machine_stall")
                                    ? std::to_string(x["misses_in_machine_stall"].get<long long>())
                                    : std::string("n/a");
    std::fprintf(stderr, "%-24s %8llu %7llu %7s %9s %9s %9s %9s | %9s %9s | %8s %8s %8s %8s\n",
                 Label(x).c_str(), x["cycles"].get<unsigned long long>(),
                 x["deadline_misses"].get<unsigned long long>(), stalled.c_str(),
                 num(x["latency_us"]["p50"]).c_str(),
                 num(x["latency_us"]["p99"]).c_str(), num(x["latency_us"]["p99_9"]).c_str(),
                 num(x["latency_us"]["max"]).c_str(), num(x["jitter_us"]["p99"]).c_str(),
                 num(x["jitter_us"]["max"]).c_str(),
                 ratio(x["ratios"]["latency_p50_to_raw_rtt_p50"]).c_str(),
                 ratio(x["ratios"]["latency_p99_to_raw_rtt_p99"]).c_str(),
                 ratio(x["ratios"]["latency_p99_to_ddsperf_rtt_p99"]).c_str(),
                 ratio(x["ratios"]["jitter_p99_to_cyclictest_p99"]).c_str());
  }
  bool legs_header = false;
  for (const auto& x : r["runs"]) {
    if (!x.contains("legs_us")) continue;
    if (!legs_header) {
      std::fprintf(stderr, "\n%-24s %19s %19s %19s %19s   (p50 / p99, us)\n", "where the latency went",
                   "state out", "to controller", "compute", "to plant");
      legs_header = true;
    }
    auto leg = [&](const char* k) {
      return num(x["legs_us"][k]["p50"]) + " / " + num(x["legs_us"][k]["p99"]);
    };
    std::fprintf(stderr, "%-24s %19s %19s %19s %19s\n", Label(x).c_str(), leg("state_out").c_str(),
                 leg("to_controller").c_str(), leg("compute").c_str(), leg("to_plant").c_str());
  }
  const auto& b = r["baseline"];
  if (b["ddsperf_rtt_us"].is_object()) {
    std::fprintf(stderr, "ddsperf round trip (2 x printed): p50 %s us, p99 %s us\n",
                 num(b["ddsperf_rtt_us"]["p50"]).c_str(), num(b["ddsperf_rtt_us"]["p99"]).c_str());
  } else {
    std::fprintf(stderr, "ddsperf: %s\n", b["ddsperf"]["reason"].dump().c_str());
  }
  for (const auto& [pairing, f] : b["raw_rtt_us"].items()) {
    if (f.is_object()) {
      std::fprintf(stderr, "raw-API round trip %s: p50 %s us, p99 %s us\n", pairing.c_str(),
                   num(f["p50"]).c_str(), num(f["p99"]).c_str());
    } else {
      std::fprintf(stderr, "raw-API %s: %s\n", pairing.c_str(), b["raw"][pairing]["reason"].dump().c_str());
    }
  }
  if (b["cyclictest_us"].is_object()) {
    std::fprintf(stderr, "cyclictest: p99 %s us, max %s us\n", num(b["cyclictest_us"]["p99"]).c_str(),
                 num(b["cyclictest_us"]["max"]).c_str());
  } else {
    std::fprintf(stderr, "cyclictest: %s\n", b["cyclictest"]["reason"].dump().c_str());
  }
  std::fprintf(stderr, "(latency and jitter in us; ratios to the baselines measured just now; "
                       "stalled: misses in a period where a CPU stood still for half of it)\n");
}

}  // namespace riderless::bench
