# The libFuzzer targets (docs/fuzzing.md): configured with clang and COVERIT_FUZZ=ON, by
# scripts/fuzz.sh. This build compiles only the sources the parsers need, again from
# their own folders, instrumented for libFuzzer, AddressSanitizer and UBSan at -O1
# (the normal build is untouched). Functions the targets cannot reach are dropped at link
# time (lld --gc-sections; ASan's global metadata and the coverage counters must let them
# go: -fsanitize-address-globals-dead-stripping, -z start-stop-gc), so a parser's file may
# call code this build does not compile
# (e.g. jobs/controller.cpp runs jobs through jobs/execute.cpp, the whole pipeline; the
# fuzzed API never starts the controller's workers).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "COVERIT_FUZZ needs clang (CXX=clang++ CC=clang; scripts/fuzz.sh does it)")
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)

set(COVERIT_FUZZ_COMPILE -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -O1 -gline-tables-only -UNDEBUG -ffunction-sections -fdata-sections
    -fsanitize-address-globals-dead-stripping)
set(COVERIT_FUZZ_LINK -fsanitize=address,undefined -fuse-ld=lld -Wl,--gc-sections -Wl,-z,start-stop-gc)

function(coverit_fuzz_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${COVERIT_FUZZ_COMPILE})
  target_link_options(${name} INTERFACE ${COVERIT_FUZZ_LINK})
  coverit_configure_target(${name})
endfunction()

set(S ${PROJECT_SOURCE_DIR})
# Mesh readers, materials, the project file, the ESICUP reader.
coverit_fuzz_library(coverit_fuzz_core
  ${S}/core/common/error.cpp ${S}/core/common/units.cpp
  ${S}/core/mesh/mesh.cpp ${S}/core/mesh/weld.cpp ${S}/core/mesh/stl.cpp ${S}/core/mesh/obj.cpp
  ${S}/core/mesh/off.cpp ${S}/core/mesh/ply.cpp ${S}/core/mesh/threemf.cpp ${S}/core/mesh/mesh_io.cpp
  ${S}/core/material/material.cpp
  ${S}/core/print/stand_up.cpp ${S}/core/segment/segment_options.cpp
  ${S}/core/project/project.cpp
  ${S}/core/nest/nest.cpp ${S}/core/nest/engine.cpp ${S}/core/nest/esicup.cpp)
target_compile_definitions(coverit_fuzz_core PUBLIC COVERIT_VERSION="${PROJECT_VERSION}"
  PRIVATE COVERIT_SOURCE_MATERIALS_DIR="${S}/firmware_profiles/materials")
target_link_libraries(coverit_fuzz_core PUBLIC Threads::Threads nlohmann_json::nlohmann_json PRIVATE tinyxml2::tinyxml2 PkgConfig::LIBZIP PkgConfig::POLYCLIPPING)

# Profiles, the protocol codecs, the layout reader.
coverit_fuzz_library(coverit_fuzz_devices
  ${S}/devices/profile/cutter_profile.cpp ${S}/devices/profile/printer_profile.cpp
  ${S}/devices/protocol/toolpath.cpp ${S}/devices/protocol/numbers.cpp ${S}/devices/protocol/hpgl.cpp
  ${S}/devices/protocol/gpgl.cpp ${S}/devices/protocol/grbl.cpp ${S}/devices/protocol/marlin.cpp
  ${S}/devices/plan/layout_input.cpp)
target_compile_definitions(coverit_fuzz_devices PRIVATE COVERIT_SOURCE_DIR="${S}"
                           COVERIT_INSTALLED_PROFILES="${COVERIT_INSTALLED_PROFILES}")
target_link_libraries(coverit_fuzz_devices PUBLIC coverit_fuzz_core PRIVATE tinyxml2::tinyxml2)

# The daemon's request handling: API server, controller (never started), store, spool.
coverit_fuzz_library(coverit_fuzz_jobs
  ${S}/jobs/job.cpp ${S}/jobs/spool.cpp ${S}/jobs/store.cpp ${S}/jobs/config.cpp
  ${S}/jobs/controller.cpp ${S}/jobs/api_server.cpp)
target_link_libraries(coverit_fuzz_jobs PUBLIC coverit_fuzz_devices PRIVATE SQLite::SQLite3 OpenSSL::Crypto PkgConfig::HTTPLIB)

coverit_fuzz_library(coverit_fuzz_entries entry_points.cpp)
target_link_libraries(coverit_fuzz_entries PUBLIC coverit_fuzz_devices)
coverit_fuzz_library(coverit_fuzz_api api_harness.cpp)
target_link_libraries(coverit_fuzz_api PUBLIC coverit_fuzz_jobs coverit_fuzz_entries)

set(COVERIT_FUZZ_TARGETS stl_ascii stl_binary obj off ply threemf project cutter_profile printer_profile
    material esicup layout_json hpgl_reply gpgl_reply grbl_reply marlin_reply)
foreach(t ${COVERIT_FUZZ_TARGETS})
  add_executable(fuzz_${t} fuzz_target.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE COVERIT_FUZZ_TARGET="${t}")
  target_compile_options(fuzz_${t} PRIVATE ${COVERIT_FUZZ_COMPILE})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE coverit_fuzz_entries)
  coverit_configure_target(fuzz_${t})
endforeach()
add_executable(fuzz_api fuzz_api.cpp)
target_compile_options(fuzz_api PRIVATE ${COVERIT_FUZZ_COMPILE})
# The controller's worker threads (Controller::start, never called here: jobs are only
# queued) run jobs through jobs/execute.cpp, i.e. the whole pipeline. ASan keeps the
# thread bodies' vtables alive past --gc-sections, so their three calls into execute.cpp
# stay unresolved instead of compiling the pipeline.
target_link_options(fuzz_api PRIVATE -fsanitize=fuzzer -Wl,--unresolved-symbols=ignore-all)
target_link_libraries(fuzz_api PRIVATE coverit_fuzz_api)
coverit_configure_target(fuzz_api)

# Seed corpora, written by the project's own writers at build time: build/seeds/TARGET/.
add_executable(make_seeds make_seeds.cpp)
target_compile_options(make_seeds PRIVATE ${COVERIT_FUZZ_COMPILE})
target_link_libraries(make_seeds PRIVATE coverit_fuzz_api)
target_link_options(make_seeds PRIVATE -Wl,--unresolved-symbols=ignore-all)
coverit_configure_target(make_seeds)
file(GLOB_RECURSE COVERIT_FUZZ_HAND_SEEDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/seeds/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/seeds
  COMMAND make_seeds ${CMAKE_BINARY_DIR}/seeds ${PROJECT_SOURCE_DIR}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_BINARY_DIR}/seeds/.stamp
  DEPENDS make_seeds ${COVERIT_FUZZ_HAND_SEEDS}
  COMMENT "Writing the fuzz seed corpora")
add_custom_target(fuzz_seeds ALL DEPENDS ${CMAKE_BINARY_DIR}/seeds/.stamp)
