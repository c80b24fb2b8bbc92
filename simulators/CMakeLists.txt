# coverit_simulators: virtual cutters (HP-GL, GP-GL, GRBL) on a pty, TCP or in process;
# the umockdev USB harness (a virtual USB cutter below libusb) when umockdev is installed;
# and the coverit-sim program.
add_library(coverit_simulators STATIC
  sim_device.cpp
  hpgl_sim.cpp
  gpgl_sim.cpp
  grbl_sim.cpp
  sim_server.cpp
  marlin_sim.cpp
  marlin_sim_server.cpp
)
target_include_directories(coverit_simulators PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_simulators PUBLIC coverit_devices Threads::Threads)
coverit_configure_target(coverit_simulators)

pkg_check_modules(UMOCKDEV IMPORTED_TARGET umockdev-1.0)
if(UMOCKDEV_FOUND)
  target_sources(coverit_simulators PRIVATE usb_sim.cpp)
  target_link_libraries(coverit_simulators PUBLIC PkgConfig::UMOCKDEV)
  target_compile_definitions(coverit_simulators PUBLIC COVERIT_HAVE_UMOCKDEV=1)
else()
  message(STATUS "umockdev-1.0 not found: no USB simulator (apt install libumockdev-dev umockdev)")
endif()
set(COVERIT_HAVE_UMOCKDEV ${UMOCKDEV_FOUND} PARENT_SCOPE)

add_executable(coverit-sim coverit_sim_main.cpp)
target_link_libraries(coverit-sim PRIVATE coverit_simulators CLI11::CLI11)
coverit_configure_target(coverit-sim)
