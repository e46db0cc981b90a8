#include "security_ratio.h"

namespace riderless::bench {

Env PlainRunEnvironment() { return {{"RIDERLESS_SECURITY", ""}, {"RIDERLESS_REQUIRE_SECURITY", ""}}; }

void AddSecurityRatios(const Measurement& plain, Measurement* secure) {
  const Figures p = Figures::Of(plain), s = Figures::Of(*secure);
  const auto ratio = [](double num, double den) {
    return den > 0 ? nlohmann::ordered_json(num / den) : nlohmann::ordered_json(nullptr);
  };
  const double p50 = p.latency_us.Percentile(0.5), p99 = p.latency_us.Percentile(0.99);
  secure->extra["plain_latency_us"] = {{"p50", p50}, {"p99", p99}};
  secure->extra["security_ratio_p50"] = ratio(s.latency_us.Percentile(0.5), p50);
  secure->extra["security_ratio_p99"] = ratio(s.latency_us.Percentile(0.99), p99);
}

}  // namespace riderless::bench
