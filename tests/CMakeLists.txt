# Tests mirror the source tree: tests/core/mesh/X_test.cpp tests core/mesh/X.
# One executable per test file, so that a broken test file does not stop the others.
find_package(GTest REQUIRED)
include(GoogleTest)

# coverit_add_test(NAME SOURCE [LIBS...]): a GoogleTest executable registered with CTest.
function(coverit_add_test name source)
  add_executable(${name} ${source} ${PROJECT_SOURCE_DIR}/tests/support/test_support.cpp)
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    COVERIT_DATA_DIR="${COVERIT_DATA_DIR}"
    COVERIT_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  coverit_configure_target(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

coverit_add_test(test_core_mesh_weld core/mesh/weld_test.cpp coverit_core)
coverit_add_test(test_core_mesh_stl core/mesh/stl_test.cpp coverit_core)
coverit_add_test(test_core_mesh_obj core/mesh/obj_test.cpp coverit_core)
coverit_add_test(test_core_mesh_off core/mesh/off_test.cpp coverit_core)
coverit_add_test(test_core_mesh_ply core/mesh/ply_test.cpp coverit_core)
coverit_add_test(test_core_mesh_threemf core/mesh/threemf_test.cpp coverit_core)
coverit_add_test(test_core_mesh_mesh_io core/mesh/mesh_io_test.cpp coverit_core)
coverit_add_test(test_core_mesh_validate core/mesh/validate_test.cpp coverit_core)
coverit_add_test(test_core_mesh_repair core/mesh/repair_test.cpp coverit_core)
coverit_add_test(test_core_mesh_real_meshes core/mesh/real_meshes_test.cpp coverit_core)
coverit_add_test(test_cli_coverit cli/coverit_cli_test.cpp coverit_core nlohmann_json::nlohmann_json)
add_dependencies(test_cli_coverit coverit coveritd coverit-sim)
