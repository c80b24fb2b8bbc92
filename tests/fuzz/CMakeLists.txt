# Replays every input a fuzzer found (tests/fuzz/regression/TARGET/*) through the same
# entry point the fuzz target uses (fuzz/entry_points.hpp, fuzz/api_harness.hpp), in the
# normal build: each must end in success or the parser's typed error, never a crash.
add_library(coverit_fuzz_entry_points STATIC
  ${PROJECT_SOURCE_DIR}/fuzz/entry_points.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/api_harness.cpp)
target_include_directories(coverit_fuzz_entry_points PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_fuzz_entry_points PUBLIC coverit_jobs coverit_devices nlohmann_json::nlohmann_json)
coverit_configure_target(coverit_fuzz_entry_points)

coverit_add_test(test_fuzz_regression regression_test.cpp coverit_fuzz_entry_points)
target_compile_definitions(test_fuzz_regression PRIVATE
  COVERIT_FUZZ_REGRESSION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regression"
  COVERIT_FUZZ_SEEDS_DIR="${PROJECT_SOURCE_DIR}/fuzz/seeds")
