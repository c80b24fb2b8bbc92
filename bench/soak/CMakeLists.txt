# bench_soak (docs/soak.md): coveritd in dry-run mode with fault injection, kills and
# restarts, jobs through the API and `coverit send`, for --minutes M (default 30).
coverit_add_bench(bench_soak soak.cpp LIBS coverit_jobs)
target_compile_definitions(bench_soak PRIVATE COVERIT_BENCH_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(bench_soak coveritd coverit)
