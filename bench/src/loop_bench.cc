#include "riderless/bench/loop_bench.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "riderless/plant/recorder.h"
#include "riderless/process/child_process.h"

namespace riderless::bench {
namespace {

using namespace std::chrono_literals;
using process::ChildProcess;

constexpr std::int64_t kPeriodNs = 10'000'000;  // the plant's period (bus::kControlPeriod)

std::vector<std::string> BusArgs(const bus::BusOptions& b, bus::Middleware m) {
  std::vector<std::string> a = {"--middleware", std::string(bus::ToString(m)), "--domain",
                                std::to_string(b.domain_id), "--interface", b.interface_address};
  std::string peers;
  for (const auto& p : b.peers) peers += (peers.empty() ? "" : ",") + p;
  if (!peers.empty()) a.insert(a.end(), {"--peers", peers});
  return a;
}

nlohmann::ordered_json LastJson(const ChildProcess& p) {
  const auto lines = p.StdoutLines();
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    auto j = nlohmann::ordered_json::parse(*it, nullptr, false);
    if (!j.is_discarded() && j.is_object()) return j;
  }
  return nullptr;
}

// The record's rows as the bench's cycles, after the warm-up; a gap of k periods between
// two rows' starts (real time, after an overrun) is k − 1 skipped periods.
void FillCycles(const plant::Record& record, const LoopOptions& o, Measurement& m) {
  using Status = plant::CommandSample::Status;
  std::int64_t last_start = 0;
  for (std::size_t i = 0; i < record.rows.size(); ++i) {
    const plant::RecordRow& r = record.rows[i];
    if (i < static_cast<std::size_t>(o.warmup)) {
      last_start = r.period_start_ns;
      continue;
    }
    if (!o.lockstep && last_start > 0) {
      for (std::int64_t t = last_start + kPeriodNs; t + kPeriodNs / 2 < r.period_start_ns; t += kPeriodNs) {
        Cycle skipped;
        skipped.scheduled_ns = skipped.woke_ns = skipped.sent_ns = t;
        skipped.skipped = true;
        m.cycles.push_back(skipped);
      }
    }
    last_start = r.period_start_ns;
    Cycle c;
    c.scheduled_ns = c.woke_ns = c.sent_ns = r.period_start_ns;
    if (r.command == Status::kFresh && std::isfinite(r.latency_us)) {
      c.answered_ns = r.period_start_ns + static_cast<std::int64_t>(std::llround(r.latency_us * 1e3));
      c.state_out_us = r.state_out_us;
      c.to_controller_us = r.to_controller_us;
      c.compute_us = r.compute_us;
      c.to_plant_us = r.to_plant_us;
    }
    m.cycles.push_back(c);
  }
}

}  // namespace

Measurement RunLoop(const LoopOptions& o, bus::Middleware plant_mw, bus::Middleware controller_mw) {
  Measurement m;
  m.kind = o.lockstep ? "loop-lockstep" : "loop-realtime";
  m.pairing = std::string(bus::ToString(plant_mw)) + ":" + std::string(bus::ToString(controller_mw));
  m.ping_middleware = std::string(bus::ToString(plant_mw));
  m.pong_middleware = std::string(bus::ToString(controller_mw));
  m.period_ns = kPeriodNs;
  m.budget_ns = kPeriodNs;
  m.jitter_measured = false;

  const std::string record = o.work_dir + "/riderless-bench-loop-" + std::to_string(::getpid()) +
                             "-" + m.kind + "-" + m.pairing + ".csv";
  const double duration_s = static_cast<double>(o.cycles + o.warmup) * 1e-2;
  std::vector<std::string> controller_argv = {o.bin_dir + "/riderless-controller", "--json",
                                              "--no-watch"};
  for (auto& a : BusArgs(o.bus, controller_mw)) controller_argv.push_back(a);
  if (o.rt) controller_argv.push_back("--rt");
  std::vector<std::string> plant_argv = {o.bin_dir + "/riderless-plant", "--scenario",
                                         "paper-controlled", "--mode",
                                         o.lockstep ? "lockstep" : "realtime", "--duration",
                                         std::to_string(duration_s), "--record", record,
                                         "--record-legs", "--json"};
  for (auto& a : BusArgs(o.bus, plant_mw)) plant_argv.push_back(a);
  if (o.rt) plant_argv.push_back("--rt");

  ChildProcess controller(controller_argv);
  ChildProcess plant(plant_argv);
  const auto budget = std::chrono::milliseconds(static_cast<long>((duration_s + o.timeout_s) * 1000));
  const int plant_rc = plant.Wait(budget);
  if (plant_rc == -1) plant.Kill();
  controller.Stop(SIGINT, 5s);
  if (plant_rc != 0) {
    ::unlink(record.c_str());
    throw std::runtime_error("riderless-plant exited " + std::to_string(plant_rc) + ": " +
                             plant.Describe() + "\n" + controller.Describe());
  }
  const nlohmann::ordered_json summary = LastJson(plant);
  const plant::Record rec = plant::ReadRecordFile(record);
  ::unlink(record.c_str());
  FillCycles(rec, o, m);
  if (summary.is_object()) {
    for (const char* k : {"period_jitter_us", "period_overruns", "periods_per_s", "fallen",
                          "late_commands", "missing_commands", "periods"}) {
      if (summary.contains(k)) m.extra[std::string("plant_") + k] = summary[k];
    }
  }
  m.extra["controller"] = LastJson(controller);
  return m;
}

}  // namespace riderless::bench
