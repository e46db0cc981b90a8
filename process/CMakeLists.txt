# riderless_process: what every executable does as a process, apart from the bus: the
# command line and exit codes (cli), signals (shutdown), real-time scheduling (realtime),
# child processes (child_process) and the stall witness that tells the machine's stalls
# from a service's missed periods (stall_witness).

# riderless_files: reading a whole file, finding a program on $PATH (no other dependency, so
# the plant's simulation can use it).
riderless_library(riderless_files SOURCES src/files.cc)

riderless_library(riderless_process
  SOURCES src/cli.cc src/shutdown.cc src/child_process.cc src/realtime.cc src/stall_witness.cc
  DEPS riderless_files CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)

# Real time: it starves a CPU on purpose, so it runs alone.
riderless_test(stall_witness_test SOURCES src/stall_witness_test.cc DEPS riderless_process
  LABELS realtime TIMEOUT 30 SERIAL)
