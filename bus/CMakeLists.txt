# The bus: one neutral interface (include/riderless/bus), two vendor backends (src/fastdds,
# src/cyclonedds). This is the only folder that sees a vendor header: the generated types
# and vendor libraries are PRIVATE dependencies, so nothing above inherits their includes.

riderless_library(riderless_bus
  SOURCES
    src/bus.cc
    src/options.cc
    src/writer_gate.cc
    src/fastdds/fast_participant.cc
    src/fastdds/fast_participant_factory.cc
    src/fastdds/fast_discovery.cc
    src/cyclonedds/cyclone_participant.cc
    src/cyclonedds/cyclone_plugin_dir.cc
    src/cyclonedds/cyclone_discovery.cc
    src/security_properties.cc
  DEPS CLI11::CLI11 Threads::Threads riderless_security
  PRIVATE_DEPS riderless_idl_fastdds riderless_idl_cyclonedds)

riderless_test(bus_options_test SOURCES src/options_test.cc DEPS riderless_bus)
riderless_test(bus_discovery_test SOURCES src/discovery_test.cc DEPS riderless_bus)
