# coverit_simulators: virtual cutters and printers; and the coverit-sim program.
add_library(coverit_simulators STATIC
  simulator_library.cpp
)
target_include_directories(coverit_simulators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_simulators PUBLIC coverit_devices)
coverit_configure_target(coverit_simulators)

add_executable(coverit-sim coverit_sim_main.cpp)
target_link_libraries(coverit-sim PRIVATE coverit_simulators CLI11::CLI11)
coverit_configure_target(coverit-sim)
