# coverit_devices: profiles, transports, protocol codecs, drivers cut planning (plan/).
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)

add_library(coverit_devices STATIC
  profile/cutter_profile.cpp
  profile/printer_profile.cpp
  profile/printer_slicer_settings.cpp
  protocol/toolpath.cpp
  protocol/numbers.cpp
  protocol/hpgl.cpp
  protocol/gpgl.cpp
  protocol/grbl.cpp
  protocol/marlin.cpp
  transport/fd_transport.cpp
  transport/termios_transport.cpp
  transport/tcp_transport.cpp
  transport/serialport_transport.cpp
  transport/usb_transport.cpp
  plan/svg_input.cpp
  plan/layout_input.cpp
  plan/layout_svg.cpp
  plan/hershey.cpp
  plan/polyline_simplify.cpp
  plan/drag_knife.cpp
  plan/loop.cpp
  plan/order.cpp
  plan/plan.cpp
  driver/driver.cpp
  driver/link.cpp
  driver/hpgl_driver.cpp
  driver/gpgl_driver.cpp
  driver/grbl_driver.cpp
  driver/gcode_program.cpp
  driver/print_journal.cpp
  driver/marlin_driver.cpp
)
target_include_directories(coverit_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(coverit_devices PRIVATE COVERIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           COVERIT_INSTALLED_PROFILES="${COVERIT_INSTALLED_PROFILES}")
target_link_libraries(coverit_devices PUBLIC coverit_core PRIVATE tinyxml2::tinyxml2 nlohmann_json::nlohmann_json PkgConfig::LIBUSB PkgConfig::LIBSERIALPORT)
coverit_configure_target(coverit_devices)
