# riderless: the umbrella command (`riderless run`). It only starts the services as
# separate processes and collects their summaries.

riderless_executable(riderless
  SOURCES src/riderless_main.cc
  DEPS riderless_bus riderless_service nlohmann_json::nlohmann_json CLI11::CLI11)
