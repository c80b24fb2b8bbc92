# coverit_simulators: virtual cutters (HP-GL, GP-GL, GRBL) on a pty, TCP or in process;
# and the coverit-sim program.
add_library(coverit_simulators STATIC
  sim_device.cpp
  hpgl_sim.cpp
  gpgl_sim.cpp
  grbl_sim.cpp
  sim_server.cpp
)
target_include_directories(coverit_simulators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_simulators PUBLIC coverit_devices Threads::Threads)
coverit_configure_target(coverit_simulators)

add_executable(coverit-sim coverit_sim_main.cpp)
target_link_libraries(coverit-sim PRIVATE coverit_simulators CLI11::CLI11)
coverit_configure_target(coverit-sim)
