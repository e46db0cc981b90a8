# riderless_process: what every executable does as a process, apart from the bus: the
# command line and exit codes (cli), signals (shutdown), real-time scheduling (realtime),
# a fleet's processes on the host's CPUs (cpu_placement),
# child processes (child_process), the stall witness that tells the machine's stalls
# from a service's missed periods (stall_witness), where the shipped data is (data_dir),
# drawing with gnuplot (gnuplot), systemd's notification and watchdog (watchdog) and how
# the allocator gives memory back (memory).

riderless_library(riderless_process
  SOURCES src/cli.cc src/shutdown.cc src/child_process.cc src/realtime.cc src/cpu_placement.cc src/stall_witness.cc
    src/data_dir.cc src/gnuplot.cc src/watchdog.cc src/memory.cc
  DEPS CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads
  PRIVATE_DEPS PkgConfig::libsystemd riderless_input)
# The version every --version prints; the source tree, where a build tree finds the shipped
# data (process/data_dir.h; an installed tree finds it beside its executables).
target_compile_definitions(riderless_process PRIVATE RIDERLESS_VERSION="${PROJECT_VERSION}"
  RIDERLESS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Real time: it starves a CPU on purpose, so it runs alone.
riderless_test(stall_witness_test SOURCES src/stall_witness_test.cc DEPS riderless_process
  LABELS realtime TIMEOUT 30 SERIAL)
# The watchdog against a notification socket of the test's own (timing: alone).
riderless_test(watchdog_test SOURCES src/watchdog_test.cc DEPS riderless_process
  LABELS realtime TIMEOUT 30 SERIAL)
riderless_test(cpu_placement_test SOURCES src/cpu_placement_test.cc DEPS riderless_process)
riderless_test(child_process_test SOURCES src/child_process_test.cc DEPS riderless_process)
# glibc's malloc thresholds against a receive buffer rolled over as Cyclone DDS's is.
riderless_test(memory_test SOURCES src/memory_test.cc DEPS riderless_process)
