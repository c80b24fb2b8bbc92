#!/usr/bin/env bash
# README command 2: install, build and run every test: the Release build, then the
# same tests again under AddressSanitizer + UBSan, the threaded parts under
# ThreadSanitizer, then every fuzz target for 60 s (each stage can be skipped:
# COVERIT_SKIP_ASAN=1, COVERIT_SKIP_TSAN=1, COVERIT_SKIP_FUZZ=1).
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$(date +%s)
stage() { echo "test.sh: $1 done at $(( $(date +%s) - t0 )) s"; }
scripts/setup.sh
stage setup
scripts/build.sh build
stage "release build"
(cd build && ctest --output-on-failure -j "$(nproc)")
stage "release tests"
if [ "${COVERIT_SKIP_ASAN:-0}" != "1" ]; then
  # -O1 with line tables only: the sanitizer build compiles about a third faster than
  # -O2 -g and still names every frame by file and line.
  scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1" -DCOVERIT_SANITIZE=address,undefined -DCOVERIT_BUILD_BENCH=OFF
  # fontconfig's process-lifetime cache is not ours to free: tests/lsan_third_party.supp.
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/../tests/lsan_third_party.supp" \
     ctest --output-on-failure -j "$(nproc)")
  stage "asan build + tests"
fi
if [ "${COVERIT_SKIP_TSAN:-0}" != "1" ]; then
  # The threaded parts under ThreadSanitizer (docs/soak.md): device drivers and transports
  # against the threaded simulators, print streaming, the daemon's controller and API, the
  # threaded nester and the segmentation's two merge-order threads. Only those test targets
  # are built (core compiles once, -O1, line tables only), to keep the stage near 10
  # minutes on 2 cores. No suppressions.
  tsan_targets=(test_devices_drivers_sim test_devices_control test_devices_marlin_sim test_jobs_controller test_jobs_api_server test_core_nest_nest test_core_segment)
  tsan_tests='^(DoneWhen|Driver|All/Faults|TimedStall|Modes/SmallBuffer|AllDrivers/Control|Quirks|Profiles/(Corruption|GarbledEnd)|MarlinStreaming|Controller|ApiServer|Base64|Nest|Segment)\.'
  gen=()
  command -v ninja >/dev/null && gen=(-G Ninja)
  [ -f build-tsan/CMakeCache.txt ] || cmake -S . -B build-tsan "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1" \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCOVERIT_SANITIZE=thread -DCOVERIT_BUILD_BENCH=OFF
  cmake --build build-tsan -j "$(nproc)" --target "${tsan_targets[@]}"
  # gcc 12's TSan needs the old address-space layout on kernels with 32 bits of mmap
  # randomness: run without ASLR where setarch can.
  norandom=()
  setarch "$(uname -m)" -R true 2>/dev/null && norandom=(setarch "$(uname -m)" -R)
  (cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" "${norandom[@]}" \
     ctest --output-on-failure -j "$(nproc)" -R "$tsan_tests")
  stage "tsan build + tests"
fi
# The parsers of outside input under libFuzzer + ASan/UBSan (docs/fuzzing.md).
scripts/fuzz.sh 60
stage fuzz
