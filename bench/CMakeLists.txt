# riderless-bench: measurement runs (latency, jitter, deadline misses) with ddsperf and
# cyclictest as the floor. The measurement records, their analysis and the report are a
# library, so that a full-loop mode (the real plant and controller) can reuse them.

riderless_library(riderless_bench
  SOURCES src/distribution.cc src/measurement.cc src/baselines.cc src/report.cc src/ping_pong.cc
  DEPS riderless_bus riderless_service nlohmann_json::nlohmann_json Threads::Threads)

riderless_executable(riderless-bench
  SOURCES src/bench_main.cc
  DEPS riderless_bench riderless_bus riderless_service CLI11::CLI11)

riderless_test(bench_report_test SOURCES src/report_test.cc DEPS riderless_bench)

# What a live gain swap costs (issue 5's benchmark): push → ack, push → first command with
# the new schedule, periods missed during the swaps.
riderless_executable(riderless-bench-swaps
  SOURCES src/swap_bench_main.cc src/run_phase.cc
  DEPS riderless_gains riderless_plant_sim riderless_bus riderless_service CLI11::CLI11
       nlohmann_json::nlohmann_json)
target_compile_definitions(riderless-bench-swaps PRIVATE
  RIDERLESS_DEFAULT_GAINS="${CMAKE_SOURCE_DIR}/gains/schedules/paper-prototype.json")

# What watching a run costs (issue 15): the live page and Prometheus scrapes against a quiet
# phase of the same run.
riderless_executable(riderless-bench-live
  SOURCES src/live_bench_main.cc src/run_phase.cc
  DEPS riderless_plant_sim riderless_bus riderless_service CLI11::CLI11
       nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB)
