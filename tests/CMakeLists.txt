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

# Who owns the command topic, as a separate process sees it.
add_executable(ownership_probe ownership_probe.cc)
target_link_libraries(ownership_probe PRIVATE riderless_bus riderless_process nlohmann_json::nlohmann_json)
target_compile_options(ownership_probe PRIVATE ${RIDERLESS_WARNINGS})
set_target_properties(ownership_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# The stall witness beside each real-time test of deploy/test.sh (not installed).
add_executable(stall_watch stall_watch.cc)
target_link_libraries(stall_watch PRIVATE riderless_process nlohmann_json::nlohmann_json)
target_compile_options(stall_watch PRIVATE ${RIDERLESS_WARNINGS})
set_target_properties(stall_watch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

# WaitUntil, which the tests below wait with (no processes, no DDS).
riderless_test(wait_until_test SOURCES wait_until_test.cc LABELS unit)
target_include_directories(wait_until_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The reference samples cover every field of every message type (no DDS).
riderless_test(reference_samples_test SOURCES reference_samples_test.cc DEPS riderless_messages)
target_include_directories(reference_samples_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

riderless_test(cross_vendor_test
  SOURCES cross_vendor_test.cc
  DEPS riderless_test_support riderless_messages nlohmann_json::nlohmann_json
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

# Plant and controller on two namespaces joined only by riderless-link's modelled radio
# (issue 26), in real time.
riderless_test(link_emulator_test
  SOURCES link_emulator_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 300 SERIAL)
if(TARGET link_emulator_test)
  add_dependencies(link_emulator_test riderless-plant riderless-controller riderless-link)
endif()

# The delay margin met through the services in lockstep with the link model (issue 26).
riderless_test(link_lockstep_test
  SOURCES link_lockstep_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 300)
if(TARGET link_lockstep_test)
  add_dependencies(link_lockstep_test riderless riderless-plant riderless-controller riderless-gains)
endif()

# The monitor against the real plant and controller (issue 6).
riderless_test(monitor_system_test
  SOURCES monitor_system_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB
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
  DEPS riderless_test_support nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB
  LABELS dds TIMEOUT 120)
if(TARGET many_bicycles_test)
  add_dependencies(many_bicycles_test riderless-plant riderless-controller riderless-monitor)
endif()

# riderless run --bicycles: twelve bicycles in real time (issue 28).
riderless_test(fleet_run_test
  SOURCES fleet_run_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 240 SERIAL)
if(TARGET fleet_run_test)
  add_dependencies(fleet_run_test riderless riderless-plant riderless-controller riderless-monitor
    riderless-bench-fleet)
endif()

# Readers for one bicycle (bus::ReaderFilter), across both vendors, in one process.
riderless_test(bus_filter_test
  SOURCES bus_filter_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 90)

# DDS partitions across the vendors (issue 28): a writer reaches its partition and a matching
# pattern only; what the vendors disagree on is refused.
riderless_test(bus_partition_test
  SOURCES bus_partition_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 90)

# The loop's bus calls allocate nothing in steady state, on either vendor (a counting malloc),
# against a peer in another process (issue 16).
riderless_test(bus_allocation_test
  SOURCES bus_allocation_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 90)
if(TARGET bus_allocation_test)
  add_dependencies(bus_allocation_test riderless-bench)
endif()

# The gains topic's sample size limit, both vendors' readers against both vendors' writers
# (issue 10).
riderless_test(gain_sample_cap_test
  SOURCES gain_sample_cap_test.cc
  DEPS riderless_test_support riderless_bus
  LABELS dds TIMEOUT 120)

# DDS Security (issue 12): secure closed loop on two hosts, attackers, refusals at start, the
# mixed-vendor handshake order.
riderless_test(security_test
  SOURCES security_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS netns TIMEOUT 180)
if(TARGET security_test)
  add_dependencies(security_test riderless riderless-plant riderless-controller riderless-monitor
    riderless-gains bus_probe)
endif()

# A secure fleet (issue 28): identities per bicycle, limited to its partition; four pairings.
riderless_test(secure_fleet_test
  SOURCES secure_fleet_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 240)
if(TARGET secure_fleet_test)
  add_dependencies(secure_fleet_test riderless riderless-plant riderless-controller riderless-monitor)
endif()

# What an operator reads and sees: the verdict and exit status of riderless run, logs on
# stderr only, --version and exit codes in every tool, the pictures (issue 14).
riderless_test(operator_view_test
  SOURCES operator_view_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 180)
if(TARGET operator_view_test)
  add_dependencies(operator_view_test riderless riderless-plant riderless-controller riderless-monitor
    riderless-gains riderless-synth riderless-bench riderless-bench-swaps riderless-bench-live)
endif()

# Every command README.md and docs/*.md show, run as they show it (tests/readme_test.sh;
# issue 14; the group coverage reads both). The run.sh, bench, security, hardware and
# failover groups are real-time runs, so they run alone.
if(RIDERLESS_BUILD_TESTS)
  # group:domain (test_domains.h, kDomainReadme: 149–153, install takes two; pictures 231, bench 229, security 230 (their fleets need domains outside the ephemeral ports, test_domains.h), hardware 133, failover 102; live 168, kDomainReadmeLive)
  set(_readme_groups coverage:0 pictures:231 report:149 synth:0 swap:150 install:151 quickstart:153 bench:229
    security:230 hardware:133 failover:102 soak:219 live:168 delay:209)
  foreach(entry IN LISTS _readme_groups)
    string(REPLACE ":" ";" entry "${entry}")
    list(GET entry 0 group)
    list(GET entry 1 domain)
    add_test(NAME readme_${group}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}
        ${domain} ${group})
    if(group STREQUAL "quickstart" OR group STREQUAL "bench" OR group STREQUAL "security" OR group STREQUAL "hardware" OR group STREQUAL "failover" OR group STREQUAL "soak")
      set_tests_properties(readme_${group} PROPERTIES LABELS realtime RUN_SERIAL TRUE TIMEOUT 300)
    else()
      set_tests_properties(readme_${group} PROPERTIES LABELS readme TIMEOUT 300)
    endif()
  endforeach()
endif()

# The house's shape (issue 17): no file over 600 lines, no function outside tests over 100
# (deploy/shape.py); and the checker finds both in a tree made to break them.
if(RIDERLESS_BUILD_TESTS)
  add_test(NAME shape COMMAND python3 ${CMAKE_SOURCE_DIR}/deploy/shape.py ${CMAKE_SOURCE_DIR})
  add_test(NAME shape_self_test COMMAND python3 ${CMAKE_SOURCE_DIR}/deploy/shape.py --self-test)
  set_tests_properties(shape shape_self_test PROPERTIES LABELS unit TIMEOUT 60)
endif()

# Tests wait for what they need (WaitUntil, wait_until.h): every sleep left in tests/ says why
# it is not synchronisation (issue 25).
if(RIDERLESS_BUILD_TESTS)
  add_test(NAME test_sleeps_say_why COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/sleep_check.py
    ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME test_sleeps_say_why_self_test
    COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/sleep_check.py --self-test)
  set_tests_properties(test_sleeps_say_why test_sleeps_say_why_self_test PROPERTIES
    LABELS unit TIMEOUT 60)
endif()

# riderless report opened in headless Chromium: self-contained, and the screenshot shows the
# figures (issue 14; test_domains.h: kDomainReport).
if(RIDERLESS_BUILD_TESTS)
  add_test(NAME report_in_chromium
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.sh ${CMAKE_BINARY_DIR}/bin 145)
  set_tests_properties(report_in_chromium PROPERTIES LABELS readme TIMEOUT 300)
endif()

# Hostile gain documents from a participant of the test's own, at a controller in a real-time
# run (issue 10): each refused with its limit, no period missed, the bicycle upright.
riderless_test(hostile_gains_test
  SOURCES hostile_gains_test.cc
  DEPS riderless_test_support riderless_gains riderless_bus nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 150 SERIAL)
if(TARGET hostile_gains_test)
  add_dependencies(hostile_gains_test riderless-plant riderless-controller)
endif()

# The hardware gateway through the board emulator on a pty (issue 13): real time, the board's
# clock paces the runs.
riderless_test(hardware_gateway_test
  SOURCES hardware_gateway_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 120 SERIAL)
if(TARGET hardware_gateway_test)
  add_dependencies(hardware_gateway_test riderless riderless-board-emulator riderless-plant riderless-controller riderless-monitor)
endif()

# Command arbitration: a standby taking over from a killed or frozen primary, controllers
# started in any order, 20 kills, every vendor pairing (issues 11 and 24).
riderless_test(ownership_test
  SOURCES ownership_test.cc
  DEPS riderless_test_support riderless_bus nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 300 SERIAL)
if(TARGET ownership_test)
  add_dependencies(ownership_test riderless-plant riderless-controller)
endif()
# Controllers joining in any order (issue 24): 10 s before the plant, with it, after it.
riderless_test(ownership_order_test
  SOURCES ownership_order_test.cc
  DEPS riderless_test_support riderless_bus nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 300 SERIAL)
if(TARGET ownership_order_test)
  add_dependencies(ownership_order_test riderless-plant riderless-controller)
endif()
# Impostors beside a controller (issue 24): the probe at strength 1000 and at 10 kHz, a stock
# Cyclone DDS outsider of either ownership.
riderless_test(ownership_hostile_test
  SOURCES ownership_hostile_test.cc
  DEPS riderless_test_support riderless_bus nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 300 SERIAL)
if(TARGET ownership_hostile_test)
  add_dependencies(ownership_hostile_test riderless-plant riderless-controller ownership_probe
    stock_cyclone_intruder)
endif()

# The live view: /metrics through promtool, the live page in headless Chromium (issue 15).
riderless_test(live_view_test
  SOURCES live_view_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json PkgConfig::CPP_HTTPLIB
  LABELS dds TIMEOUT 120)
if(TARGET live_view_test)
  add_dependencies(live_view_test riderless-plant riderless-controller riderless-monitor)
endif()

# riderless echo and riderless topics against real services, through each vendor (issue 15).
riderless_test(topics_echo_test
  SOURCES topics_echo_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 120)
if(TARGET topics_echo_test)
  add_dependencies(topics_echo_test riderless riderless-plant riderless-controller)
endif()

# Stock tools (issue 15): an independent Cyclone DDS subscriber with the shipped
# deploy/dds/cyclonedds.xml, and --network vendor with both vendors' shipped files.
add_executable(stock_cyclone_subscriber stock_cyclone_subscriber.c)
target_link_libraries(stock_cyclone_subscriber PRIVATE riderless_idl_cyclonedds CycloneDDS::ddsc)
set_target_properties(stock_cyclone_subscriber PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
# Issue 24's outsider: Cyclone's C API, a command writer of either ownership (ownership_test).
add_executable(stock_cyclone_intruder stock_cyclone_intruder.c)
target_link_libraries(stock_cyclone_intruder PRIVATE riderless_idl_cyclonedds CycloneDDS::ddsc)
set_target_properties(stock_cyclone_intruder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
riderless_test(stock_tools_test
  SOURCES stock_tools_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 120)
if(TARGET stock_tools_test)
  add_dependencies(stock_tools_test stock_cyclone_subscriber riderless riderless-plant riderless-controller)
endif()

# Issue 29: the sensor chain and the estimator through the real services (lockstep), and
# behind the hardware gateway with a version-1 board and a wrong wheel radius (real time).
riderless_test(sensors_services_test
  SOURCES sensors_services_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS dds TIMEOUT 300)
if(TARGET sensors_services_test)
  add_dependencies(sensors_services_test riderless riderless-plant riderless-controller riderless-monitor)
endif()
riderless_test(sensors_board_test
  SOURCES sensors_board_test.cc
  DEPS riderless_test_support nlohmann_json::nlohmann_json
  LABELS realtime TIMEOUT 120 SERIAL)
if(TARGET sensors_board_test)
  add_dependencies(sensors_board_test riderless riderless-board-emulator riderless-plant riderless-controller riderless-monitor)
endif()
