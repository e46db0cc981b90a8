# The bus: one neutral interface (include/riderless/bus), two vendor backends (src/fastdds,
# src/cyclonedds). This is the only folder that sees a vendor header: the generated types
# and vendor libraries are PRIVATE dependencies, so nothing above inherits their includes.

# riderless_messages: the message types as plain C++ values, generated from the one IDL at
# build time with the field lists both backends iterate (idl/gen_messages.py), and the
# inline bounded string they use. Header-only and vendor-free: the monitor and the
# controller's loop read messages through it without linking the bus.
set(RIDERLESS_MESSAGES_DIR ${CMAKE_BINARY_DIR}/idl/gen/messages)
set(RIDERLESS_MESSAGES_H ${RIDERLESS_MESSAGES_DIR}/riderless/bus/messages.h)
add_custom_command(
  OUTPUT ${RIDERLESS_MESSAGES_H}
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/idl/gen_messages.py
          ${CMAKE_SOURCE_DIR}/idl/riderless.idl ${RIDERLESS_MESSAGES_H}
  DEPENDS ${CMAKE_SOURCE_DIR}/idl/riderless.idl ${CMAKE_SOURCE_DIR}/idl/gen_messages.py
  COMMENT "gen_messages.py riderless.idl"
  VERBATIM)
add_custom_target(riderless_messages_h DEPENDS ${RIDERLESS_MESSAGES_H})
add_library(riderless_messages INTERFACE)
target_include_directories(riderless_messages INTERFACE
  ${RIDERLESS_MESSAGES_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/include)
add_dependencies(riderless_messages riderless_messages_h)

riderless_library(riderless_bus
  SOURCES
    src/bus.cc
    src/options.cc
    src/fleet_layout.cc
    src/writer_id.cc
    src/fastdds/fast_participant.cc
    src/fastdds/fast_participant_factory.cc
    src/fastdds/fast_discovery.cc
    src/cyclonedds/cyclone_participant.cc
    src/cyclonedds/cyclone_plugin_dir.cc
    src/cyclonedds/cyclone_pooled_type.cc
    src/cyclonedds/cyclone_discovery.cc
    src/security_properties.cc
  DEPS riderless_messages CLI11::CLI11 Threads::Threads riderless_security
  PRIVATE_DEPS riderless_idl_fastdds riderless_idl_cyclonedds)

riderless_test(bus_options_test SOURCES src/options_test.cc DEPS riderless_bus)
riderless_test(bus_discovery_test SOURCES src/discovery_test.cc DEPS riderless_bus)
riderless_test(bus_fleet_layout_test SOURCES src/fleet_layout_test.cc DEPS riderless_bus)
riderless_test(bus_reader_history_test SOURCES src/reader_history_test.cc DEPS riderless_bus)
