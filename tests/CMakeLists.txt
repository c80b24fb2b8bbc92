# Tests mirror the source tree: tests/core/mesh/X_test.cpp tests core/mesh/X. Each
# folder lists its own tests. One executable per test file, so that a broken test file
# does not stop the others.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(coverit_test_support STATIC support/test_support.cpp support/broken_corpus.cpp support/standin_charts.cpp)
target_link_libraries(coverit_test_support PUBLIC coverit_core GTest::gtest)
target_include_directories(coverit_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverit_test_support PRIVATE
  COVERIT_DATA_DIR="${COVERIT_DATA_DIR}"
  COVERIT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
coverit_configure_target(coverit_test_support)

# coverit_add_test_executable(NAME SOURCE [LIBS...]): a GoogleTest executable, not yet
# registered (for tests that need a wrapper, see tests/devices).
function(coverit_add_test_executable name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE coverit_test_support GTest::gtest GTest::gtest_main ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  coverit_configure_target(${name})
endfunction()

# coverit_add_test(NAME SOURCE [LIBS...]): a GoogleTest executable registered with CTest.
function(coverit_add_test name source)
  coverit_add_test_executable(${name} ${source} ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(core/mesh)
add_subdirectory(core/segment)
add_subdirectory(cli)
add_subdirectory(devices)
add_subdirectory(core/print)
add_subdirectory(core/flatten)
add_subdirectory(core/export)
add_subdirectory(core/guide)
add_subdirectory(core/material)
add_subdirectory(core/nest)
add_subdirectory(core/common)
add_subdirectory(core/project)
add_subdirectory(jobs)
add_subdirectory(web)
add_subdirectory(fuzz)
