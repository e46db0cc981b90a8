#include "fleet_verdict.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace riderless::tools {
namespace {

const nlohmann::json kNull = nullptr;

double Number(const nlohmann::json& j, const char* key, double fallback = NAN) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

std::string Fmt(const char* format, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

nlohmann::json BicycleRunSummary(const nlohmann::json& fleet, const nlohmann::json& bicycle) {
  const auto id = bicycle.value("id", 0);
  nlohmann::json events = nlohmann::json::array();
  for (const auto& e : fleet.value("monitor_events", nlohmann::json::array())) {
    if (e.is_object() && e.value("bicycle_id", -1) == id) events.push_back(e);
  }
  nlohmann::json codes = bicycle.value("exit_codes", nlohmann::json::object());
  codes["monitor"] = fleet.value("exit_codes", nlohmann::json::object()).value("monitor", 0);
  nlohmann::json run = {{"scenario", fleet.value("scenario", "")},
                        {"mode", fleet.value("mode", "")},
                        {"domain", fleet.value("domain", 0)},
                        {"bicycle_id", id},
                        {"middleware", bicycle.value("middleware", kNull)},
                        {"plant", bicycle.value("plant", kNull)},
                        {"controller", bicycle.value("controller", kNull)},
                        {"standby", bicycle.value("standby", kNull)},
                        {"monitor", fleet.value("monitor", kNull)},
                        {"monitor_events", std::move(events)},
                        {"exit_codes", std::move(codes)},
                        {"interrupted", fleet.value("interrupted", false)}};
  return run;
}

nlohmann::json FleetVerdict::ToJson() const {
  nlohmann::json each = nlohmann::json::array();
  for (const auto& b : bicycles) each.push_back(b.ToJson());
  return {{"exit_code", exit_code}, {"failures", failures}, {"bicycles", std::move(each)}};
}

FleetVerdict JudgeFleet(const nlohmann::json& fleet) {
  FleetVerdict v;
  const auto bicycles = fleet.value("bicycles", nlohmann::json::array());
  int as_expected = 0;
  for (const auto& b : bicycles) {
    RunVerdict one = JudgeRun(BicycleRunSummary(fleet, b));
    for (const auto& f : one.failures) {
      v.failures.push_back("bicycle " + std::to_string(b.value("id", 0)) + ": " + f);
    }
    as_expected += one.exit_code == kRunAsExpected;
    v.bicycles.push_back(std::move(one));
  }
  const auto& monitor = fleet.value("monitor", kNull);
  if (monitor.is_object()) {
    const int seen = monitor.value("bicycles", 0);
    if (seen < static_cast<int>(bicycles.size())) {
      v.failures.push_back("the monitor saw " + std::to_string(seen) + " of " +
                           std::to_string(bicycles.size()) + " bicycles");
    }
    nlohmann::json domain_wide = nlohmann::json::array();
    for (const auto& e : fleet.value("monitor_events", nlohmann::json::array())) {
      if (e.is_object() && e.value("bicycle_id", -1) == 0) domain_wide.push_back(e);
    }
    std::vector<std::string> ignored;
    if (fleet.value("mode", std::string()) == "lockstep") ignored = {"deadline", "liveness"};
    const std::string level = MonitorEndLevel(domain_wide, ignored);
    if (level == "ERROR" || level == "STALE") {
      v.failures.push_back("the monitor ended at " + level + " for the domain");
    }
  }
  if (fleet.value("interrupted", false)) {
    v.exit_code = kRunInterrupted;
  } else if (!v.failures.empty() || as_expected < static_cast<int>(bicycles.size())) {
    v.exit_code = kRunFailed;
  }
  return v;
}

std::string FormatFleetVerdict(const nlohmann::json& fleet, const FleetVerdict& v) {
  const auto bicycles = fleet.value("bicycles", nlohmann::json::array());
  int ok = 0;
  for (const auto& b : v.bicycles) ok += b.exit_code == kRunAsExpected;
  std::ostringstream os;
  os << fleet.value("scenario", "") << " (" << fleet.value("mode", "") << "), "
     << bicycles.size() << " bicycles on domain " << fleet.value("domain", 0) << ": " << ok
     << " of " << bicycles.size() << " as expected\n";
  for (std::size_t i = 0; i < bicycles.size() && i < v.bicycles.size(); ++i) {
    const auto& b = bicycles[i];
    const auto& plant = b.value("plant", kNull);
    const auto& mw = b.value("middleware", kNull);
    os << "  bicycle " << b.value("id", 0) << "  " << mw.value("plant", "?") << ":"
       << mw.value("controller", "?") << "  ";
    if (!plant.is_object()) {
      os << "no summary";
    } else {
      const double peak = Number(plant, "phi_max_abs_rad") * 180 / M_PI;
      const auto& latency = plant.value("latency_us", kNull);
      os << (plant.value("fallen", false) ? Fmt("FELL at %.2f s", Number(plant, "t_end")) : "upright")
         << Fmt(", roll peak %.2f deg, latency p50 %.0f / p99 %.0f us", peak,
                Number(latency, "p50"), Number(latency, "p99"))
         << ", " << plant.value("missing_commands", 0) << " missing";
    }
    os << (v.bicycles[i].exit_code == kRunAsExpected ? "  as expected\n" : "  NOT as expected\n");
  }
  const auto& monitor = fleet.value("monitor", kNull);
  if (monitor.is_object()) {
    os << "  monitor   " << fleet.value("monitor_middleware", kNull).dump() << ": saw "
       << monitor.value("bicycles", 0) << " bicycles; worst level "
       << monitor.value("worst_level", "?") << "\n";
  }
  os << "  partitions " << fleet.value("partitions", "?") << ", " << fleet.value("participants", 0)
     << " participants on this host\n";
  for (const auto& f : v.failures) os << "  " << f << "\n";
  os << "  exit " << v.exit_code << "\n";
  return os.str();
}

}  // namespace riderless::tools
