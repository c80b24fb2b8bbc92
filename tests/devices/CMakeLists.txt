# Tests of devices/: profiles, codecs, transports, drivers against the simulators.
set(COVERIT_DEVICE_TEST_DEFS COVERIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(t profile hpgl gpgl grbl)
  coverit_add_test(test_devices_${t} ${t}_test.cpp coverit_devices)
  target_compile_definitions(test_devices_${t} PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
endforeach()
coverit_add_test(test_devices_drivers_sim drivers_sim_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_drivers_sim PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
