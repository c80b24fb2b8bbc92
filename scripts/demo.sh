#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the bundled model: first
# `coverit cover` (every output in out/bunny), then the machine jobs through the daemon
# in dry-run mode (simulated devices): prepare the bunny in felt, cut its layout on a
# simulated Silhouette Cameo 4, slice the etched print with PrusaSlicer and print it on a
# simulated Marlin printer; the jobs' outputs are downloaded into out/daemon/job-N.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
build/bin/coverit --verbose info data/meshes/bunny.obj --no-self-intersections
build/bin/coverit --verbose cover data/meshes/bunny.obj --size-mm 100 --up y --material felt --out out/bunny
echo "demo: results in out/bunny (report.json, layout.svg/pdf/dxf, print.3mf/stl, guide.glb, assembly.pdf, project.json)"

# The machine jobs through coveritd (dry run: every device is its simulator).
run=out/daemon
rm -rf "$run"
mkdir -p "$run"
cat > "$run/coveritd.json" <<'JSON'
{"devices": {"cutter": "sim:silhouette-cameo-4", "printer": "sim:generic-marlin2"}, "sim_speed": 100}
JSON
build/bin/coveritd --config "$run/coveritd.json" --port 0 --data-dir "$run/data" --dry-run > "$run/coveritd.log" 2>&1 &
daemon=$!
trap 'kill "$daemon" 2>/dev/null || true' EXIT
for _ in $(seq 100); do
  [ -s "$run/data/port" ] && break
  kill -0 "$daemon" 2>/dev/null || { cat "$run/coveritd.log" >&2; exit 1; }
  sleep 0.1
done
dd=(--data-dir "$run/data")
build/bin/coverit send data/meshes/bunny.obj --size-mm 100 --material felt --sheet-width-mm 290 \
  --device cutter --printer printer --y-up "${dd[@]}"
status=0
for job in 1 2 3; do
  build/bin/coverit watch "$job" "${dd[@]}" || status=3
done
build/bin/coverit jobs "${dd[@]}"
for job in 1 2 3; do
  build/bin/coverit artifacts "$job" --out "$run/job-$job" "${dd[@]}"
done
kill "$daemon" 2>/dev/null || true
wait "$daemon" 2>/dev/null || true
trap - EXIT
echo "demo: machine jobs in $run: job-1 (prepare: layout.svg, print.stl), job-2 (cut: recording.json of the simulated cutter), job-3 (print: print.gcode sliced from print.stl, moves.json of the simulated printer)"
exit "$status"
