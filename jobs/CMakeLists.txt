# coverit_jobs: job store, queue, workers, HTTP API; and the coveritd daemon.
add_library(coverit_jobs STATIC
  jobs_library.cpp
)
target_include_directories(coverit_jobs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_jobs PUBLIC coverit_devices)
coverit_configure_target(coverit_jobs)

add_executable(coveritd coveritd_main.cpp)
target_link_libraries(coveritd PRIVATE coverit_jobs CLI11::CLI11)
coverit_configure_target(coveritd)
