#!/usr/bin/env bash
# README command 2: install, build and run every test: the Release build, then the
# broken-input corpus and CLI tests again under AddressSanitizer + UBSan, then every
# fuzz target for 60 s (scripts/fuzz.sh; COVERIT_SKIP_FUZZ=1 skips it).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
(cd build && ctest --output-on-failure -j "$(nproc)")
if [ "${COVERIT_SKIP_ASAN:-0}" != "1" ]; then
  scripts/build.sh build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOVERIT_SANITIZE=address,undefined -DCOVERIT_BUILD_BENCH=OFF
  # fontconfig's process-lifetime cache is not ours to free: tests/lsan_third_party.supp.
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/../tests/lsan_third_party.supp" \
     ctest --output-on-failure -j "$(nproc)")
fi
# The parsers of outside input under libFuzzer + ASan/UBSan (docs/fuzzing.md).
scripts/fuzz.sh 60
