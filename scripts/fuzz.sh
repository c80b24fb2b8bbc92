#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang, COVERIT_FUZZ=ON) and runs each for SECONDS
# (default 60), two at a time. A crash, a leak, a timeout (an input over 1 s) or running
# out of memory (over 512 MiB) fails the run; libFuzzer's reproducer is kept in
# BUILD/findings/TARGET/ and its log in BUILD/logs/TARGET.log. Prints a table at the end:
# executions, exec/s, seed files, corpus files (inputs the fuzzer kept, over all runs),
# growth ((seeds + corpus) / seeds), findings, peak RSS, wall time.
#   scripts/fuzz.sh [SECONDS]
# Environment:
#   COVERIT_SKIP_FUZZ=1          do nothing (the test command's fuzz stage is skipped)
#   COVERIT_FUZZ_BUILD=DIR       build folder (default build-fuzz)
#   COVERIT_FUZZ_TARGETS="a b"   only these targets (default: all)
#   COVERIT_FUZZ_PARALLEL=N      targets at once (default 2)
#   COVERIT_FUZZ_NICE=N          run the fuzzers under nice -n N (default 0)
# The corpus of each target grows in BUILD/corpus/TARGET across runs; the seeds
# (BUILD/seeds/TARGET, written by fuzz/make_seeds) and the kept findings
# (tests/fuzz/regression/TARGET) are read too. docs/fuzzing.md has the details.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${COVERIT_SKIP_FUZZ:-0}" = "1" ]; then
  echo "fuzz: skipped (COVERIT_SKIP_FUZZ=1)"
  exit 0
fi
seconds=${1:-60}
dir=${COVERIT_FUZZ_BUILD:-build-fuzz}
parallel=${COVERIT_FUZZ_PARALLEL:-2}
nice_level=${COVERIT_FUZZ_NICE:-0}
all_targets=(stl_ascii stl_binary obj off ply threemf project cutter_profile printer_profile material
             esicup layout_json hpgl_reply gpgl_reply grbl_reply marlin_reply api)
read -r -a targets <<< "${COVERIT_FUZZ_TARGETS:-${all_targets[*]}}"

dict_of() {
  case "$1" in
    project|esicup|layout_json) echo fuzz/dict/json.dict ;;
    cutter_profile|printer_profile|material) echo fuzz/dict/xml.dict ;;
    *) [ -f "fuzz/dict/$1.dict" ] && echo "fuzz/dict/$1.dict" || true ;;
  esac
}

build_start=$(date +%s)
gen=()
command -v ninja >/dev/null && gen=(-G Ninja)
if [ ! -f "$dir/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DCOVERIT_FUZZ=ON >/dev/null
fi
build_targets=(fuzz_seeds)
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$dir" -j "$(nproc)" --target "${build_targets[@]}"
build_s=$(( $(date +%s) - build_start ))
echo "fuzz: build took ${build_s} s"

mkdir -p "$dir/logs" "$dir/findings"
run_one() {
  local t=$1
  local corpus="$dir/corpus/$t" findings="$dir/findings/$t/"
  rm -rf "$findings"  # this run's findings only
  mkdir -p "$corpus" "$findings"
  local extra=()
  [ -d "$dir/seeds/$t" ] && extra+=("$dir/seeds/$t")
  [ -d "tests/fuzz/regression/$t" ] && extra+=("tests/fuzz/regression/$t")
  local dict
  dict=$(dict_of "$t")
  local args=(-max_total_time="$seconds" -timeout=1 -rss_limit_mb=512 -malloc_limit_mb=512 -print_final_stats=1
              -artifact_prefix="$findings" -close_fd_mask=1)
  [ -n "$dict" ] && args+=(-dict="$dict")
  local start rc=0
  start=$(date +%s)
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0 UBSAN_OPTIONS=print_stacktrace=1 \
    nice -n "$nice_level" "$dir/bin/fuzz_$t" "${args[@]}" "$corpus" "${extra[@]}" >"$dir/logs/$t.log" 2>&1 || rc=$?
  echo "$rc $(( $(date +%s) - start ))" >"$dir/logs/$t.result"
}

run_start=$(date +%s)
running=0
for t in "${targets[@]}"; do
  if [ "$running" -ge "$parallel" ]; then
    wait -n || true
    running=$((running - 1))
  fi
  echo "fuzz: $t for ${seconds} s"
  run_one "$t" &
  running=$((running + 1))
done
wait || true
run_s=$(( $(date +%s) - run_start ))

stat() { grep -o "stat::$2: *[0-9]*" "$dir/logs/$1.log" | tail -1 | grep -o "[0-9]*$" || echo "?"; }
failed=()
printf "\n%-16s %10s %8s %6s %7s %7s %7s %8s %6s  %s\n" target execs exec/s seeds corpus growth crashes "peak MiB" time result
for t in "${targets[@]}"; do
  read -r rc secs <"$dir/logs/$t.result" || { rc=1; secs=0; }
  seeds=$(ls "$dir/seeds/$t" 2>/dev/null | wc -l)
  corpus=$(ls "$dir/corpus/$t" | wc -l)
  crashes=$(ls "$dir/findings/$t" | wc -l)
  result=ok
  if [ "$rc" != "0" ]; then
    result=$(grep -o -m1 "ERROR: libFuzzer: [a-z-]*\|ERROR: LeakSanitizer\|ERROR: AddressSanitizer: [a-z-]*\|runtime error\|escaped" "$dir/logs/$t.log" | head -1)
    result="FAILED (${result:-exit $rc})"
    failed+=("$t")
  fi
  growth=$(awk -v s="$seeds" -v c="$corpus" 'BEGIN { printf "%.1fx", (s + c) / (s > 0 ? s : 1) }')
  printf "%-16s %10s %8s %6s %7s %7s %7s %8s %5ss  %s\n" "$t" "$(stat "$t" number_of_executed_units)" \
    "$(stat "$t" average_exec_per_sec)" "$seeds" "$corpus" "$growth" "$crashes" "$(stat "$t" peak_rss_mb)" "$secs" "$result"
done
echo "fuzz: build ${build_s} s, runs ${run_s} s (${#targets[@]} targets x ${seconds} s, ${parallel} at a time)"
if [ ${#failed[@]} -gt 0 ]; then
  for t in "${failed[@]}"; do
    echo "---- $t ($dir/logs/$t.log, reproducer in $dir/findings/$t/):"
    grep -v "^#\|^INFO\|^\s*$\|NEW_FUNC" "$dir/logs/$t.log" | tail -40
  done
  echo "fuzz: FAILED: ${failed[*]}"
  exit 1
fi
echo "fuzz: every target ran clean"
