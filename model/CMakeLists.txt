# riderless_model: the LPV bicycle. A(v), B, E from the paper or from the Whipple-Carvallo
# geometry, loading from a parameter file, eigen-analysis and exact ZOH discretization.
# Depends only on Eigen and nlohmann-json (for the parameter file).

riderless_library(riderless_model
  SOURCES
    src/lpv_model.cc
    src/paper_model.cc
    src/whipple.cc
    src/model_loader.cc
    src/analysis.cc
    src/discretize.cc
    src/model_box.cc
  DEPS Eigen3::Eigen riderless_check
  PRIVATE_DEPS riderless_input nlohmann_json::nlohmann_json)

riderless_test(riderless_model_test
  SOURCES
    src/lpv_model_test.cc
    src/paper_model_test.cc
    src/whipple_test.cc
    src/model_loader_test.cc
    src/analysis_test.cc
    src/discretize_test.cc
    src/model_box_test.cc
  DEPS riderless_model
  LABELS model)
if(TARGET riderless_model_test)
  target_compile_definitions(riderless_model_test PRIVATE
    RIDERLESS_MODEL_TESTDATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
endif()

riderless_benchmark(riderless_model_discretize_benchmark
  SOURCES discretize_benchmark.cc
  DEPS riderless_model)
