# riderless: the umbrella command. It only starts the services as separate processes and
# collects their summaries (and makes and checks DDS Security deployments). One file per subcommand, src/<name>_command.cc (picked up here
# by name), and one line for it in the dispatch table, src/subcommands.cc.

file(GLOB riderless_subcommand_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*_command.cc)
riderless_executable(riderless
  SOURCES src/riderless_main.cc src/subcommands.cc ${riderless_subcommand_sources}
  DEPS riderless_bus riderless_process riderless_plant_sim riderless_security nlohmann_json::nlohmann_json CLI11::CLI11)
