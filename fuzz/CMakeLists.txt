# Fuzz targets, one per reader of outside data (issue 10). Each target's source defines
# LLVMFuzzerTestOneInput and is built twice:
#   <name>_replay   always (with the tests): replays the seed corpus and every input a fuzzing
#                   run found crashing (regressions/<name>/) as the CTest test fuzz_replay_<name>
#   <name>_fuzz     with -DRIDERLESS_FUZZ=ON (clang, libFuzzer): the fuzzer itself, all of them
#                   built by the target riderless_fuzz; run them with fuzz/run.sh (docs/outside-data.md)
# Seeds are the valid files the project ships, plus seeds/<name>/ where it ships none.

if(RIDERLESS_FUZZ)
  add_custom_target(riderless_fuzz)
endif()

# riderless_fuzz_target(NAME SOURCE file DEPS ... SEEDS files-or-folders ...)
function(riderless_fuzz_target name)
  cmake_parse_arguments(ARG "" "SOURCE" "DEPS;SEEDS;EXTRA_SOURCES" ${ARGN})
  set(seeds ${ARG_SEEDS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
    list(APPEND seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${name})
  endif()
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(inputs ${seeds})
  if(EXISTS ${regressions})
    list(APPEND inputs ${regressions})
  endif()
  # What fuzz/run.sh reads: the seed folders and files of each target.
  string(REPLACE ";" "|" joined "${inputs}")
  set_property(GLOBAL APPEND PROPERTY RIDERLESS_FUZZ_SEEDS "${name}=${joined}")
  if(RIDERLESS_FUZZ)
    add_executable(${name}_fuzz ${ARG_SOURCE} ${ARG_EXTRA_SOURCES})
    target_link_libraries(${name}_fuzz PRIVATE ${ARG_DEPS})
    target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
    set_target_properties(${name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
    add_dependencies(riderless_fuzz ${name}_fuzz)
  elseif(RIDERLESS_BUILD_TESTS)
    add_executable(${name}_replay ${ARG_SOURCE} ${ARG_EXTRA_SOURCES} replay_main.cc)
    target_compile_options(${name}_replay PRIVATE ${RIDERLESS_WARNINGS})
    target_link_libraries(${name}_replay PRIVATE ${ARG_DEPS})
    set_target_properties(${name}_replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    add_test(NAME fuzz_replay_${name} COMMAND ${name}_replay ${inputs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
  endif()
endfunction()

riderless_fuzz_target(gain_schedule SOURCE gain_schedule_fuzz.cc DEPS riderless_gains
  SEEDS ${CMAKE_SOURCE_DIR}/gains/schedules)
riderless_fuzz_target(bicycle_file SOURCE bicycle_file_fuzz.cc DEPS riderless_model
  SEEDS ${CMAKE_SOURCE_DIR}/model/data)
riderless_fuzz_target(scenario SOURCE scenario_fuzz.cc DEPS riderless_plant_sim
  SEEDS ${CMAKE_SOURCE_DIR}/plant/data/slap-gust.json)
riderless_fuzz_target(speed_profile SOURCE speed_profile_fuzz.cc DEPS riderless_plant_sim
  SEEDS ${CMAKE_SOURCE_DIR}/plant/data/coast-2.1-1.6.csv)
riderless_fuzz_target(record SOURCE record_fuzz.cc DEPS riderless_plant_sim)
riderless_fuzz_target(monitor_config SOURCE monitor_config_fuzz.cc DEPS riderless_monitor
  SEEDS ${CMAKE_SOURCE_DIR}/monitor/monitor-config.example.json)
# Commands from any writer on the domain, through the plant's arbitration (issue 24). The
# arbiter's sources and the writer id's, not riderless_bus: a fuzz build compiles no vendor code.
riderless_fuzz_target(command_arbiter SOURCE command_arbiter_fuzz.cc
  EXTRA_SOURCES ${CMAKE_SOURCE_DIR}/plant/src/command_arbiter.cc
    ${CMAKE_SOURCE_DIR}/services/bus/src/writer_id.cc
  DEPS riderless_messages)
foreach(_t command_arbiter_fuzz command_arbiter_replay)
  if(TARGET ${_t})
    target_include_directories(${_t} PRIVATE ${CMAKE_SOURCE_DIR}/plant/include)
  endif()
endforeach()
# The serial line from a board: splitter, codec and estimator (seeds: frames the emulator sends).
riderless_fuzz_target(board_link SOURCE board_link_fuzz.cc DEPS riderless_plant_sim riderless_board)
# The baseline parsers without the rest of riderless_bench (which links the bus): a fuzz build
# then compiles no vendor code at all.
riderless_fuzz_target(baselines SOURCE baselines_fuzz.cc
  EXTRA_SOURCES ${CMAKE_SOURCE_DIR}/bench/src/baseline_parsers.cc
  DEPS riderless_input nlohmann_json::nlohmann_json)
if(TARGET baselines_fuzz)
  target_include_directories(baselines_fuzz PRIVATE ${CMAKE_SOURCE_DIR}/bench/include)
endif()
if(TARGET baselines_replay)
  target_include_directories(baselines_replay PRIVATE ${CMAKE_SOURCE_DIR}/bench/include)
endif()

# fuzz/run.sh reads the seeds from here.
get_property(_seeds GLOBAL PROPERTY RIDERLESS_FUZZ_SEEDS)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz/seeds.txt "")
foreach(entry IN LISTS _seeds)
  file(APPEND ${CMAKE_BINARY_DIR}/fuzz/seeds.txt "${entry}\n")
endforeach()

# The fuzzers themselves, a few seconds a target, in every test run (deploy/fuzz.sh builds
# them with clang into build-fuzz/). It takes both cores, so CTest runs nothing beside it.
if(RIDERLESS_BUILD_TESTS AND NOT RIDERLESS_FUZZ)
  add_test(NAME fuzz_run COMMAND bash ${CMAKE_SOURCE_DIR}/deploy/fuzz.sh 6)
  set_tests_properties(fuzz_run PROPERTIES LABELS fuzz PROCESSORS 2 TIMEOUT 1500)
endif()
