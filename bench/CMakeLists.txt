# riderless-bench: measurement runs (latency, jitter, deadline misses) with ddsperf and
# cyclictest as the floor. The measurement records, their analysis and the report are a
# library, so that a full-loop mode (the real plant and controller) can reuse them.

riderless_library(riderless_bench
  SOURCES src/distribution.cc src/measurement.cc src/baselines.cc src/baseline_parsers.cc src/report.cc src/ping_pong.cc
    src/loop_bench.cc
  DEPS riderless_bus riderless_process riderless_plant_sim nlohmann_json::nlohmann_json
    Threads::Threads
  PRIVATE_DEPS riderless_input)

riderless_executable(riderless-bench
  SOURCES src/bench_main.cc src/report_table.cc src/security_ratio.cc src/fleet_alias.cc
  DEPS riderless_bench riderless_bus riderless_process CLI11::CLI11)
# --loop runs the real services; the raw-API floor runs beside ddsperf.
add_dependencies(riderless-bench riderless-plant riderless-controller riderless-bench-fleet riderless-raw-cyclonedds
  riderless-raw-fastdds)

riderless_test(bench_report_test SOURCES src/report_test.cc DEPS riderless_bench)

# What a live gain swap costs (issue 5's benchmark): push → ack, push → first command with
# the new schedule, periods missed during the swaps.
riderless_executable(riderless-bench-swaps
  SOURCES src/swap_bench_main.cc src/run_phase.cc
  DEPS riderless_gains riderless_plant_sim riderless_bus riderless_process CLI11::CLI11
       nlohmann_json::nlohmann_json)
target_compile_definitions(riderless-bench-swaps PRIVATE
  RIDERLESS_DEFAULT_GAINS="${CMAKE_SOURCE_DIR}/gains/schedules/paper-prototype.json")

# The raw-API floor (bench/raw/): the bench's round trip on each vendor's own API, with the
# bus's types, topics and QoS — the one place outside services/bus/ that includes a vendor
# header, because measuring the vendor without the bus is its point. riderless-bench runs
# them beside ddsperf (baselines.h). They are the bench's internal helpers, not commands: they
# live where helpers live (libexec/riderless, in the build tree and installed), off the PATH.
foreach(vendor cyclonedds fastdds)
  if(vendor STREQUAL "cyclonedds")
    add_executable(riderless-raw-${vendor} raw/cyclonedds_ping_pong.c)
  else()
    add_executable(riderless-raw-${vendor} raw/fastdds_ping_pong.cc)
  endif()
  target_link_libraries(riderless-raw-${vendor} PRIVATE riderless_idl_${vendor})
  target_compile_options(riderless-raw-${vendor} PRIVATE -Wall -Wextra $<$<BOOL:${RIDERLESS_WERROR}>:-Werror>)
  set_target_properties(riderless-raw-${vendor} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/libexec/riderless)
  install(TARGETS riderless-raw-${vendor} RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/riderless)
endforeach()

# What watching a run costs (issue 15): the live page and Prometheus scrapes against a quiet
# phase of the same run.
riderless_executable(riderless-bench-live
  SOURCES src/live_bench_main.cc src/run_phase.cc
  DEPS riderless_plant_sim riderless_bus riderless_process CLI11::CLI11
       nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB)

# A modelled link between two network namespaces over TUN (issue 26): the plant in one, the
# controller in the other.
riderless_executable(riderless-link
  SOURCES src/link_main.cc src/tun_link.cc
  DEPS riderless_link_model riderless_plant_sim riderless_process CLI11::CLI11 nlohmann_json::nlohmann_json
    Threads::Threads)

# What one bicycle costs as the fleet on its domain grows (issue 28).
riderless_executable(riderless-bench-fleet
  SOURCES src/fleet_bench_main.cc src/fleet_bench.cc src/netns_hosts.cc
  DEPS riderless_bus riderless_process CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(riderless-bench-fleet riderless-plant riderless-controller)

# The paper's run across a grid of modelled links, plain and predicted (issue 26).
riderless_executable(riderless-bench-link
  SOURCES src/link_sweep_main.cc src/link_sweep.cc
  DEPS riderless_gains riderless_plant_sim riderless_process CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(riderless-bench-link riderless riderless-plant riderless-controller)
