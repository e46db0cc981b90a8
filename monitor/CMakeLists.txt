# riderless-monitor: a rule engine that knows nothing of DDS (fed samples and time, unit
# tested with synthetic streams), and the service that wires it to the bus.

# The rules, one class each (src/rules/), behind rule.h; the engine only routes samples.
set(RIDERLESS_MONITOR_RULES saturation roll deadline gains liveness bus_topic link intrusion)
list(TRANSFORM RIDERLESS_MONITOR_RULES PREPEND src/rules/ OUTPUT_VARIABLE _rules)
list(TRANSFORM _rules APPEND .cc OUTPUT_VARIABLE _rule_sources)
list(TRANSFORM _rules APPEND _test.cc OUTPUT_VARIABLE _rule_tests)
riderless_library(riderless_monitor
  SOURCES src/channel.cc src/config.cc src/engine.cc src/monitor_loop.cc src/output.cc
    ${_rule_sources}
  DEPS riderless_messages nlohmann_json::nlohmann_json
  PRIVATE_DEPS riderless_input)
target_include_directories(riderless_monitor PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The engine and the loop (monitor_loop.h) read the bus's plain message structs
# (riderless_messages: header-only, no vendor code) but link nothing of the bus, so their
# tests and benchmark carry no DDS.

riderless_executable(riderless-monitor
  SOURCES src/monitor_main.cc src/live_view.cc src/health_writers.cc
  DEPS riderless_monitor riderless_gains riderless_bus riderless_process riderless_live Threads::Threads)
riderless_embed(riderless-monitor ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/index.html kDashboardHtml)

riderless_test(monitor_engine_test SOURCES src/engine_test.cc ${_rule_tests} DEPS riderless_monitor)
if(TARGET monitor_engine_test)
  target_include_directories(monitor_engine_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()
riderless_test(monitor_config_test SOURCES src/config_test.cc DEPS riderless_monitor)
# The loop on scripted arrivals: the rule engine and the message structs, nothing of DDS
# (checked below, so that a bus dependency creeping into riderless_monitor fails here).
riderless_test(monitor_loop_test SOURCES src/monitor_loop_test.cc DEPS riderless_monitor)
# The monitor's Health writers, one per bicycle partition (health_writers.h), on recorded writers.
riderless_test(monitor_health_writers_test SOURCES src/health_writers_test.cc src/health_writers.cc
  DEPS riderless_bus)
riderless_benchmark(monitor_rules_benchmark
  SOURCES rules_benchmark.cc
  DEPS riderless_monitor)
if(TARGET monitor_config_test)
  target_compile_definitions(monitor_config_test PRIVATE
    RIDERLESS_MONITOR_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

# What the loop's test links, walked to the bottom: none of it may be the bus or a vendor's
# DDS (ldd build/tests/monitor_loop_test shows neither libfastrtps nor libddsc).
function(riderless_monitor_forbid_dds target)
  set(pending ${target})
  set(seen "")
  while(pending)
    list(POP_FRONT pending t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    if(t MATCHES "^(riderless_bus|riderless_idl_.*|fastrtps|fastcdr|CycloneDDS::.*)$")
      message(FATAL_ERROR "${target} must link no DDS, but reaches ${t}")
    endif()
    get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
    get_target_property(type ${t} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(own ${t} LINK_LIBRARIES)
      if(own)
        list(APPEND deps ${own})
      endif()
    endif()
    foreach(d IN LISTS deps)
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" d "${d}")
      list(APPEND pending ${d})
    endforeach()
  endwhile()
endfunction()
if(TARGET monitor_loop_test)
  riderless_monitor_forbid_dds(monitor_loop_test)
endif()
