# The bus: one neutral interface (include/riderless/bus), two vendor backends (src/fastdds,
# src/cyclonedds). This is the only folder that sees a vendor header: the generated types
# and vendor libraries are PRIVATE dependencies, so nothing above inherits their includes.

riderless_library(riderless_bus
  SOURCES
    src/bus.cc
    src/options.cc
    src/fastdds/fast_participant.cc
    src/fastdds/fast_discovery.cc
    src/cyclonedds/cyclone_participant.cc
    src/cyclonedds/cyclone_discovery.cc
  DEPS CLI11::CLI11 Threads::Threads
  PRIVATE_DEPS riderless_idl_fastdds riderless_idl_cyclonedds)

# Process-level helpers every executable shares (command line, exit codes).
riderless_library(riderless_service
  SOURCES src/cli.cc src/latency_histogram.cc src/shutdown.cc src/child_process.cc src/realtime.cc
    src/stall_witness.cc
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)

riderless_test(bus_options_test SOURCES src/options_test.cc DEPS riderless_bus)
riderless_test(latency_histogram_test SOURCES src/latency_histogram_test.cc DEPS riderless_service)
# Real time: it starves a CPU on purpose, so it runs alone.
riderless_test(stall_witness_test SOURCES src/stall_witness_test.cc DEPS riderless_service
  LABELS realtime TIMEOUT 30 SERIAL)
