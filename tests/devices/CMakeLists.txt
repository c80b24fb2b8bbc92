# Tests of devices/: profiles, codecs, transports, drivers against the simulators.
set(COVERIT_DEVICE_TEST_DEFS COVERIT_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(t profile hpgl gpgl grbl marlin)
  coverit_add_test(test_devices_${t} ${t}_test.cpp coverit_devices)
  target_compile_definitions(test_devices_${t} PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
endforeach()
coverit_add_test(test_devices_drivers_sim drivers_sim_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_drivers_sim PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
coverit_add_test(test_devices_hp2xx hp2xx_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_hp2xx PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
coverit_add_test(test_devices_control control_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_control PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
coverit_add_test(test_devices_layout layout_test.cpp coverit_devices)
coverit_add_test(test_devices_marlin_sim marlin_sim_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_marlin_sim PRIVATE ${COVERIT_DEVICE_TEST_DEFS})

# GP-GL through the real libusb transport against the umockdev-attached virtual Silhouette.
# The test process needs libumockdev-preload in LD_PRELOAD: ctest runs it (and its test
# discovery) through umockdev-wrapper, or, in a sanitizer build, with the sanitizer runtime
# first in LD_PRELOAD (ASan refuses to run when another preload comes before it).
if(COVERIT_HAVE_UMOCKDEV)
  coverit_add_test_executable(test_devices_usb_sim usb_sim_test.cpp coverit_devices coverit_simulators)
  target_compile_definitions(test_devices_usb_sim PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
  if(COVERIT_SANITIZE MATCHES "address")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE COVERIT_ASAN_RUNTIME OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(COVERIT_UMOCKDEV_RUNNER env
        "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_umockdev.supp"
        "LD_PRELOAD=${COVERIT_ASAN_RUNTIME}:libumockdev-preload.so.0")
  else()
    set(COVERIT_UMOCKDEV_RUNNER umockdev-wrapper)
  endif()
  set_target_properties(test_devices_usb_sim PROPERTIES CROSSCOMPILING_EMULATOR "${COVERIT_UMOCKDEV_RUNNER}")
  gtest_discover_tests(test_devices_usb_sim DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endif()

# The CLI end to end: a layout JSON of 20 patches cut on the USB simulator (coverit
# re-executes itself with the umockdev preload).
if(COVERIT_HAVE_UMOCKDEV)
  add_test(NAME cli_cut_layout_sim_usb
           COMMAND coverit cut ${CMAKE_CURRENT_SOURCE_DIR}/layout_20.json --device sim-usb:silhouette-cameo-4 --sim-speed 50 --json)
  set_tests_properties(cli_cut_layout_sim_usb PROPERTIES TIMEOUT 60
                       PASS_REGULAR_EXPRESSION "\"outlines_done\": 20" FAIL_REGULAR_EXPRESSION "\"overflows\": [1-9]")
endif()

# Cut planning (devices/plan): geometry and order, and the planner against the simulators.
coverit_add_test(test_devices_plan plan_test.cpp coverit_devices)
target_compile_definitions(test_devices_plan PRIVATE ${COVERIT_DEVICE_TEST_DEFS})
coverit_add_test(test_devices_plan_sim plan_sim_test.cpp coverit_devices coverit_simulators)
target_compile_definitions(test_devices_plan_sim PRIVATE ${COVERIT_DEVICE_TEST_DEFS})

# The planner through the CLI: coverit plan (lengths, fit errors) and coverit cut sending
# the planned paths (20 parts and the blade-orienting pre-cut) to the GRBL simulator.
add_test(NAME cli_plan_layout COMMAND coverit plan ${CMAKE_CURRENT_SOURCE_DIR}/layout_20.json --device grbl-drag-knife --json)
set_tests_properties(cli_plan_layout PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "\"compensated\": true")
add_test(NAME cli_plan_does_not_fit COMMAND coverit plan ${CMAKE_CURRENT_SOURCE_DIR}/layout_20.json --device grbl-drag-knife --origin-mm 0,390)
set_tests_properties(cli_plan_does_not_fit PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "does not fit the cut area of grbl-drag-knife .*too long by")
add_test(NAME cli_cut_planned_sim COMMAND coverit cut ${CMAKE_CURRENT_SOURCE_DIR}/layout_20.json --device sim:grbl-drag-knife --sim-speed 100 --json)
set_tests_properties(cli_cut_planned_sim PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "\"outlines_done\": 21" FAIL_REGULAR_EXPRESSION "\"overflows\": [1-9]")
