// riderless-bench-fleet: what one bicycle costs as the fleet on its domain grows (issue 28).
// See fleet_bench.h and docs/fleet.md.

#include <algorithm>
#include <iostream>

#include <CLI/CLI.hpp>

#include "fleet_bench.h"
#include "riderless/bus/fleet_layout.h"
#include "riderless/process/child_process.h"
#include "riderless/process/cli.h"

int main(int argc, char** argv) {
  using namespace riderless;
  return process::RunMain("riderless-bench-fleet", [&] {
    CLI::App app{"riderless-bench-fleet: N bicycles (a plant and a controller each) on one domain, "
                 "on this host or on network-namespace hosts, the paper's controlled run in real time, for each N of a list: "
                 "CPU and resident memory per process, time to every bicycle controlled, "
                 "command latency and misses, and the ratios to the first N",
                 "riderless-bench-fleet"};
    app.footer("Exit status: 0 every run ran (a fall is reported, not a failure); 1 a run failed; 2 usage.");
    bench::FleetBenchOptions o;
    bool json = false;
    app.add_option("--bicycles", o.bicycles, "fleet sizes, in turn")
        ->delimiter(',')
        ->check(CLI::Range(1, 57))
        ->capture_default_str();
    app.add_option("--duration", o.duration_s, "each plant's run, s")
        ->check(CLI::Range(5.0, 3600.0))
        ->capture_default_str();
    app.add_option("--middleware", o.middleware, "every process's: cyclonedds | fastdds")
        ->check(CLI::IsMember({"cyclonedds", "fastdds"}))
        ->capture_default_str();
    app.add_option("--partitions", o.partitions, "bicycle | default (every process's --partitions)")
        ->check(CLI::IsMember({"bicycle", "default"}))
        ->capture_default_str();
    app.add_option_function<std::string>(
           "--discovery", [&o](const std::string& v) { o.fleet_discovery = v == "fleet"; },
           "fleet: each process discovers its bicycle's other one only, as `riderless run "
           "--bicycles` starts them (default); all: every participant index")
        ->check(CLI::IsMember({"fleet", "all"}));
    app.add_option_function<std::string>(
           "--phases", [&o](const std::string& v) { o.spread_phases = v == "spread"; },
           "spread: bicycle i's periods start (i-1)/N of a period after bicycle 1's, as `riderless "
           "run --bicycles` starts them (default); free: where each plant's start fell")
        ->check(CLI::IsMember({"spread", "free"}));
    app.add_option("--domains", o.domains,
                   "per N, in turn: shared (every bicycle on --domain) and/or own (bicycle i on "
                   "domain --domain + i - 1: the floor, a fleet that shares no DDS domain)")
        ->delimiter(',')
        ->check(CLI::IsMember({"shared", "own"}))
        ->capture_default_str();
    app.add_option("--hosts", o.hosts,
                   "1: this host, loopback; 2..3: network namespaces joined by veth to a bridge, "
                   "bicycle i's plant on host (i-1) mod H and its controller on the next (root)")
        ->check(CLI::Range(1, 3))
        ->capture_default_str();
    app.add_flag("--rt", o.rt, "every plant and controller with --rt (SCHED_FIFO, locked memory; root)");
    app.add_option_function<std::string>(
           "--cpus", [&o](const std::string& v) { o.cpus = process::ParseCpuPlacement(v); },
           "any: where the scheduler puts each process (default); bicycle: a bicycle's plant and "
           "controller on one CPU, bicycle i on the ((i-1) mod C)-th usable CPU, as `riderless run "
           "--cpus bicycle`; first-alone: bicycle 1 alone on the last CPU, the others on the rest "
           "(its cost at N against N = 1, nothing but the domain shared)")
        ->check(CLI::IsMember({"any", "bicycle", "first-alone"}));
    app.add_option("--domain", o.domain, "DDS domain id (default: $RIDERLESS_DOMAIN, else 0)")
        ->envname("RIDERLESS_DOMAIN")
        ->check(CLI::Range(0, 232));
    app.add_flag("--json", json, "one JSON object instead of the table");
    process::ParseOrExit(app, argc, argv);
    o.bin_dir = process::ExecutableDir();
    const int largest = *std::max_element(o.bicycles.begin(), o.bicycles.end());
    const bool own = std::find(o.domains.begin(), o.domains.end(), "own") != o.domains.end();
    if (own && o.domain + largest - 1 > 232) {
      std::cerr << "riderless-bench-fleet: error: --domains own puts bicycle " << largest
                << " on domain " << o.domain + largest - 1
                << ", past the last DDS domain id 232; give a --domain of at most "
                << 233 - largest << "\n";
      return 2;
    }
    if (const auto w = bus::FleetPortsWarning(o.domain, bus::FleetMaxParticipantIndex({.bicycles = largest}));
        !w.empty()) {
      std::cerr << "riderless-bench-fleet: warning: " << w << "\n";
    }
    // On own domains every bicycle is a fleet of one; their ports rise with the domain id.
    if (own) {
      if (const auto w = bus::FleetPortsWarning(o.domain + largest - 1, bus::FleetMaxParticipantIndex({.bicycles = 1}));
          !w.empty()) {
        std::cerr << "riderless-bench-fleet: warning: --domains own: " << w << "\n";
      }
    }
    // Refused here, not after the first fleet started: a placement this host cannot give.
    (void)process::CpusOfBicycle(o.cpus, 1);
    const auto result = bench::RunFleetBench(o);
    if (json) {
      std::cout << result.dump() << std::endl;
    } else {
      std::cout << bench::FormatFleetBench(result);
    }
    return 0;
  });
}
