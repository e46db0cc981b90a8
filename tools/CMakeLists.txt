# riderless: the umbrella command. It only starts the services as separate processes,
# judges and draws their runs, reports on the paper, and makes and checks DDS Security
# deployments. One file per subcommand, src/<name>_command.cc (picked up here by name),
# and one line for it in the dispatch table, src/subcommands.cc. What the subcommands
# share, and what is unit-tested, is riderless_tools.

riderless_library(riderless_tools
  SOURCES src/verdict.cc src/fleet_verdict.cc src/run_plot.cc src/record_figures.cc src/paper_claims.cc src/report_html.cc
    src/slap_account.cc src/sensor_account.cc
  DEPS riderless_plant_sim riderless_gains riderless_process nlohmann_json::nlohmann_json)

file(GLOB riderless_subcommand_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*_command.cc)
riderless_executable(riderless
  SOURCES src/riderless_main.cc src/subcommands.cc ${riderless_subcommand_sources}
    src/message_json.cc src/run_services.cc
  DEPS riderless_tools riderless_gains_plot riderless_gains_robustness riderless_model riderless_bus riderless_process riderless_security
    nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::CPP_HTTPLIB)

riderless_test(riderless_tools_test SOURCES src/verdict_test.cc src/fleet_verdict_test.cc src/slap_account_test.cc
  src/sensor_account_test.cc
  DEPS riderless_tools LABELS tools)
if(TARGET riderless_tools_test)
  target_compile_definitions(riderless_tools_test PRIVATE
    RIDERLESS_GAINS_SCHEDULES="${CMAKE_SOURCE_DIR}/gains/schedules")
endif()
# riderless echo's JSON: every IDL field (read from idl/riderless.idl), hostile text.
riderless_test(message_json_test SOURCES src/message_json_test.cc src/message_json.cc
  DEPS riderless_bus nlohmann_json::nlohmann_json LABELS tools)
if(TARGET message_json_test)
  target_compile_definitions(message_json_test PRIVATE
    RIDERLESS_IDL_FILE="${CMAKE_SOURCE_DIR}/idl/riderless.idl")
endif()
