# coverit_devices: transports, protocol codecs, drivers, profiles, cut planning.
add_library(coverit_devices STATIC
  device_library.cpp
)
target_include_directories(coverit_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(coverit_devices PUBLIC coverit_core)
coverit_configure_target(coverit_devices)
