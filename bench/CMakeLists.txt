# Benchmarks: each prints a table and a ratio against a baseline measured in the same run.
add_executable(bench_mesh_load mesh_load.cpp)
target_link_libraries(bench_mesh_load PRIVATE coverit_core)
set_target_properties(bench_mesh_load PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
coverit_configure_target(bench_mesh_load)

add_executable(bench_broken_corpus broken_corpus.cpp ${PROJECT_SOURCE_DIR}/tests/support/broken_corpus.cpp)
target_link_libraries(bench_broken_corpus PRIVATE coverit_core)
set_target_properties(bench_broken_corpus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
coverit_configure_target(bench_broken_corpus)

add_executable(bench_flatten flatten.cpp ${PROJECT_SOURCE_DIR}/tests/support/standin_charts.cpp)
target_link_libraries(bench_flatten PRIVATE coverit_core)
set_target_properties(bench_flatten PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
coverit_configure_target(bench_flatten)
