# The gain schedule file and its one parser, the real-time evaluator, the closed-loop check
# (riderless_gains), and the paper's LMI synthesis on CSDP, SDPA and DSDP (riderless_gains_synth).
# Tools: riderless-synth (design), riderless-gains (check/show, and push over the bus).

# SDPA is a static library: it needs the MUMPS (sequential), OpenBLAS and gfortran libraries
# it was built with. The package records that link line as SDPA_LIBS in its make.inc.
set(RIDERLESS_SDPA_MAKE_INC /usr/share/sdpa/make.inc CACHE FILEPATH "SDPA's make.inc")
if(NOT EXISTS ${RIDERLESS_SDPA_MAKE_INC})
  message(FATAL_ERROR "riderless: ${RIDERLESS_SDPA_MAKE_INC} not found; install libsdpa-dev")
endif()
file(STRINGS ${RIDERLESS_SDPA_MAKE_INC} _sdpa_libs_line REGEX "^SDPA_LIBS[ \t]*=")
string(REGEX REPLACE "^SDPA_LIBS[ \t]*=[ \t]*" "" _sdpa_libs "${_sdpa_libs_line}")
separate_arguments(RIDERLESS_SDPA_LINK UNIX_COMMAND "${_sdpa_libs}")

# riderless_gains: what the controller and every tool need — the file and its parser, the
# real-time evaluator, the closed-loop check. No solver in it.
riderless_library(riderless_gains
  SOURCES
    src/gain_schedule.cc
    src/require_same_model.cc
    src/schedule_id.cc
    src/atomic_write.cc
    src/gain_schedule_evaluator.cc
    src/bounded_matrix.cc
    src/segment_proof.cc
    src/schedule_check.cc
    src/delay_margin.cc
  DEPS riderless_model Eigen3::Eigen
  PRIVATE_DEPS riderless_input nlohmann_json::nlohmann_json)

# riderless_gains_synth: the LMI synthesis and the three SDP solvers (design tools only).
riderless_library(riderless_gains_synth
  SOURCES
    src/sdp_problem.cc
    src/sdp_solver.cc
    src/csdp_solver.cc
    src/sdpa_solver.cc
    src/sdpa_threads.cc
    src/dsdp_solver.cc
    src/stdout_capture.cc
    src/lmi_synthesis.cc
    src/held_input_design.cc
  DEPS riderless_gains riderless_model Eigen3::Eigen
  PRIVATE_DEPS Threads::Threads
    ${CSDP_LIBRARY} ${DSDP_LIBRARY} ${RIDERLESS_SDPA_LINK} ${LAPACK_LIBRARIES})
target_include_directories(riderless_gains_synth PRIVATE ${CSDP_INCLUDE_DIR} ${DSDP_INCLUDE_DIR}
  ${SDPA_INCLUDE_DIR})
# SDPA starts a thread per block and iteration; src/sdpa_threads.h runs them in the caller,
# through these wraps of the statically linked calls (they pass everything else through).
target_link_options(riderless_gains_synth INTERFACE
  "LINKER:--wrap=pthread_create" "LINKER:--wrap=pthread_join"
  "LINKER:--wrap=pthread_mutex_lock" "LINKER:--wrap=pthread_mutex_unlock")
# The vendors' headers are not -Wpedantic clean.
set_source_files_properties(src/sdpa_solver.cc src/sdpa_threads.cc src/csdp_solver.cc src/dsdp_solver.cc
  PROPERTIES COMPILE_OPTIONS "-Wno-pedantic;-Wno-unused-parameter;-Wno-register")

# riderless_gains_plot: a schedule drawn as the paper's Figs. 5, 12 and 16 (gnuplot), for
# riderless-gains show --plot and riderless report.
riderless_library(riderless_gains_plot
  SOURCES src/schedule_plot.cc
  DEPS riderless_gains riderless_process Eigen3::Eigen)

# The tools take their command line the way every riderless executable does
# (riderless_process), and `push` talks over the bus.
riderless_executable(riderless-synth SOURCES tools/riderless_synth_main.cc
  DEPS riderless_gains_synth riderless_process CLI11::CLI11 nlohmann_json::nlohmann_json)
riderless_executable(riderless-gains SOURCES tools/riderless_gains_main.cc tools/gains_push.cc
  DEPS riderless_gains riderless_gains_plot riderless_input riderless_bus riderless_process CLI11::CLI11 nlohmann_json::nlohmann_json)

riderless_test(riderless_gains_test
  SOURCES
    src/gain_schedule_test.cc
    src/gain_schedule_limits_test.cc
    src/gain_schedule_evaluator_test.cc
    src/sdp_solver_test.cc
    src/lmi_synthesis_test.cc
    src/schedule_check_test.cc
    src/bounded_matrix_test.cc
    src/segment_proof_test.cc
    src/paper_schedule_test.cc
    src/delay_margin_test.cc
    src/held_input_design_test.cc
    src/schedule_plot_test.cc
  DEPS riderless_gains_synth riderless_gains_plot nlohmann_json::nlohmann_json
  LABELS gains)
if(TARGET riderless_gains_test)
  target_compile_definitions(riderless_gains_test PRIVATE
    RIDERLESS_GAINS_SCHEDULES="${CMAKE_CURRENT_SOURCE_DIR}/schedules")
endif()

if(RIDERLESS_BUILD_TESTS)
  add_test(NAME riderless_gains_cli
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tools/cli_test.sh ${CMAKE_BINARY_DIR}/bin
      ${CMAKE_CURRENT_SOURCE_DIR}/schedules)
  set_tests_properties(riderless_gains_cli PROPERTIES LABELS gains TIMEOUT 120)
endif()

riderless_benchmark(riderless_gains_evaluator_benchmark
  SOURCES gain_schedule_evaluator_benchmark.cc DEPS riderless_gains)
if(TARGET riderless_gains_evaluator_benchmark)
  target_compile_definitions(riderless_gains_evaluator_benchmark PRIVATE
    RIDERLESS_GAINS_SCHEDULES="${CMAKE_CURRENT_SOURCE_DIR}/schedules")
endif()
riderless_benchmark(riderless_gains_synth_benchmark
  SOURCES synth_benchmark.cc DEPS riderless_gains_synth)

# Issue 29: per speed, what the closed loop tolerates (speed error, gain and disk margins,
# the roll recoverable under the actuator limit: an invariant-ellipsoid SDP and a simulation).
riderless_library(riderless_gains_robustness
  SOURCES src/robustness.cc src/robustness_plot.cc
  DEPS riderless_gains riderless_gains_synth riderless_model riderless_process Eigen3::Eigen
    nlohmann_json::nlohmann_json)
target_link_libraries(riderless-gains PRIVATE riderless_gains_robustness)
riderless_test(robustness_test
  SOURCES src/robustness_test.cc
  DEPS riderless_gains_robustness
  LABELS gains)
if(TARGET robustness_test)
  target_compile_definitions(robustness_test PRIVATE
    RIDERLESS_GAINS_SCHEDULES="${CMAKE_CURRENT_SOURCE_DIR}/schedules"
    RIDERLESS_GAINS_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/src/testdata")
endif()
