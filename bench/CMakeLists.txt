# Benchmarks: each prints a table and a ratio against a baseline measured in the same run.
# coverit_add_bench(NAME SOURCES... LIBS libs...)
function(coverit_add_bench name)
  cmake_parse_arguments(B "" "" "LIBS" ${ARGN})
  add_executable(${name} ${B_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${B_LIBS})
  target_compile_definitions(${name} PRIVATE COVERIT_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  coverit_configure_target(${name})
endfunction()

coverit_add_bench(bench_mesh_load mesh_load.cpp LIBS coverit_core)
coverit_add_bench(bench_broken_corpus broken_corpus.cpp ${PROJECT_SOURCE_DIR}/tests/support/broken_corpus.cpp LIBS coverit_core)
coverit_add_bench(bench_stream stream.cpp LIBS coverit_simulators)
