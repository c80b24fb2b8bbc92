# Benchmarks: each prints a table and a ratio against a baseline measured in the same run.
add_executable(bench_mesh_load mesh_load.cpp)
target_link_libraries(bench_mesh_load PRIVATE coverit_core)
set_target_properties(bench_mesh_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
coverit_configure_target(bench_mesh_load)
add_executable(bench_nest nest.cpp)
target_link_libraries(bench_nest PRIVATE coverit_core)
set_target_properties(bench_nest PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
coverit_configure_target(bench_nest)
