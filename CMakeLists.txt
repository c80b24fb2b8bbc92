cmake_minimum_required(VERSION 3.22)
project(coverit VERSION 0.1.0 LANGUAGES C CXX)

# Cover-it: from a 3D model to patches, layouts, etched prints and machine jobs.
# One target per component, explicit source lists, warnings on per target.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(COVERIT_BUILD_TESTS "Build the unit and integration tests" ON)
option(COVERIT_BUILD_BENCH "Build the benchmarks under bench/" ON)
set(COVERIT_SANITIZE "" CACHE STRING "Sanitizers for a checking build, e.g. address,undefined or thread")

# Where the test meshes are (scripts/setup.sh fills it; never committed).
set(COVERIT_DATA_DIR "${CMAKE_SOURCE_DIR}/data" CACHE PATH "Folder with the fetched test meshes")

include(cmake/CoveritTarget.cmake)
include(GNUInstallDirs)
# Where `cmake --install` puts the profiles; the programs read them from there when the
# source tree they were built from is gone (COVERIT_PROFILES overrides both).
set(COVERIT_INSTALLED_PROFILES "${CMAKE_INSTALL_FULL_DATADIR}/coverit/firmware_profiles")

# The fuzz build (scripts/fuzz.sh, docs/fuzzing.md): clang, only the libFuzzer targets of
# fuzz/ and the sources they need; nothing else of the project is configured.
option(COVERIT_FUZZ "Build only the libFuzzer targets under fuzz/ (needs clang)" OFF)
if(COVERIT_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyxml2 REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(CGAL 5.5 REQUIRED)

add_subdirectory(core)
add_subdirectory(devices)
add_subdirectory(jobs)
add_subdirectory(simulators)
add_subdirectory(cli)
add_subdirectory(dist)
add_subdirectory(web)

if(COVERIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(COVERIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
