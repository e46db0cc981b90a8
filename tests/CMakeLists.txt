# Integration tests: real processes on the real middleware, each test on its own DDS domain
# (test_domains.h), all DDS traffic on loopback or in network namespaces the tests create.

add_library(riderless_test_support INTERFACE)
target_include_directories(riderless_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(riderless_test_support INTERFACE riderless_process riderless_plant_sim)
target_compile_definitions(riderless_test_support INTERFACE
  RIDERLESS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  RIDERLESS_TEST_BIN_DIR="${CMAKE_BINARY_DIR}/tests"
  RIDERLESS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# A helper process for the bus tests (not installed).
add_executable(bus_probe bus_probe.cc)
target_link_libraries(bus_probe PRIVATE riderless_bus riderless_process nlohmann_json::nlohmann_json)
target_compile_options(bus_probe PRIVATE ${RIDERLESS_WARNINGS})
set_target_properties(bus_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

riderless_test(cross_vendor_test
  SOURCES cross_vendor_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 90)
add_dependencies(cross_vendor_test bus_probe)

# riderless-monitor as a real process, fed by an in-test bus participant on the other vendor.
riderless_test(monitor_process_test
  SOURCES monitor_process_test.cc
  DEPS riderless_test_support riderless_bus nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 60)
add_dependencies(monitor_process_test riderless-monitor)

# riderless-bench as a real process: a short run's report, CSV and picture.
riderless_test(bench_process_test
  SOURCES bench_process_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 120)
add_dependencies(bench_process_test riderless-bench riderless-raw-cyclonedds riderless-raw-fastdds)

# The paper's experiments through real processes, each vendor pairing (issue 5).
riderless_test(closed_loop_test
  SOURCES closed_loop_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 120)
if(TARGET closed_loop_test)
  add_dependencies(closed_loop_test riderless riderless-plant riderless-controller riderless-monitor)
endif()

# Real-time runs: timing matters, so they run alone (RUN_SERIAL) and assert behaviour only.
riderless_test(controller_restart_test
  SOURCES controller_restart_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 120 SERIAL)
if(TARGET controller_restart_test)
  add_dependencies(controller_restart_test riderless-plant riderless-controller)
endif()
riderless_test(live_swap_test
  SOURCES live_swap_test.cc
  DEPS riderless_test_support riderless_gains riderless_bus nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 120 SERIAL)
if(TARGET live_swap_test)
  add_dependencies(live_swap_test riderless-plant riderless-controller riderless-gains)
endif()

# Two hosts in network namespaces (root; skipped otherwise).
riderless_test(multi_host_test
  SOURCES multi_host_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS netns TIMEOUT 120)
if(TARGET multi_host_test)
  add_dependencies(multi_host_test riderless-plant riderless-controller)
endif()

# The monitor against the real plant and controller (issue 6).
riderless_test(monitor_system_test
  SOURCES monitor_system_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 120 SERIAL)
if(TARGET monitor_system_test)
  add_dependencies(monitor_system_test riderless riderless-plant riderless-controller riderless-monitor)
endif()
riderless_test(controller_input_test
  SOURCES controller_input_test.cc
  DEPS riderless_test_support riderless_bus nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 60)
if(TARGET controller_input_test)
  add_dependencies(controller_input_test riderless-controller)
endif()

# Many bicycles on one domain: keyed topics, one monitor for all.
riderless_test(many_bicycles_test
  SOURCES many_bicycles_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 120)
if(TARGET many_bicycles_test)
  add_dependencies(many_bicycles_test riderless-plant riderless-controller riderless-monitor)
endif()

# Readers for one bicycle (bus::ReaderFilter), across both vendors, in one process.
riderless_test(bus_filter_test
  SOURCES bus_filter_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 90)

# The loop's bus calls allocate nothing in steady state, on either vendor (a counting malloc),
# against a peer in another process. Fails today on Cyclone's State write (issue 16 notes).
riderless_test(bus_allocation_test
  SOURCES bus_allocation_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 90)
add_dependencies(bus_allocation_test riderless-bench)
